// cf_fault_recording: copies a frame recording (docs/capture.md) with camera faults put in,
// for the end-to-end tests of `canefollow run --frames` (apps/canefollow/test/run_faults_test.sh).
// Reads and writes with the library's FrameRecordingReader/Writer (no second implementation
// of the format). Times are seconds after the recording's first arrival.
//
//   cf_fault_recording IN OUT FAULT...
//     drop:CAMS:T0:T1     the frames of CAMS arriving in [T0, T1) are left out: holes in the
//                         driver's sequence numbers, as a driver that dropped them
//     freeze-same:CAM:T   from T on, every frame of CAM is its last frame before T again: the
//                         same JPEG, capture time and sequence number (a driver handing back
//                         its last buffer)
//     freeze-new:CAM:T    ... the same JPEG with the frame's own capture time and sequence
//                         number (a driver or camera repeating the image with fresh stamps)
//     unplug:CAMS:T       no frames of CAMS from T on (the device gone)
//   CAMS: a camera index, a comma-separated list, or `all`.
// Exit 0, one line per camera on stdout (`camera C: R read, W written, P repeated`, P the
// frames a freeze wrote again); bad arguments or an unreadable recording: exit 2 with one line
// naming it.
#include <cstdio>
#include <exception>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "canefollow/capture/frame_recording.hpp"

namespace {

using canefollow::capture::FrameRecord;
using canefollow::capture::kMaxRecordedCameras;

enum class Kind { kDrop, kFreezeSame, kFreezeNew, kUnplug };

struct Fault {
  Kind kind = Kind::kDrop;
  std::vector<bool> cameras = std::vector<bool>(kMaxRecordedCameras, false);
  double t0_s = 0.0;
  double t1_s = 0.0;
};

struct BadArgument : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream ss(s);
  std::string p;
  while (std::getline(ss, p, sep)) parts.push_back(p);
  return parts;
}

double parse_time(const std::string& s, const std::string& arg) {
  std::size_t used = 0;
  double t = -1.0;
  try {
    t = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || !(t >= 0.0))
    throw BadArgument(arg + ": time '" + s + "'; allowed: seconds >= 0");
  return t;
}

Fault parse_fault(const std::string& arg) {
  const std::vector<std::string> f = split(arg, ':');
  Fault fault;
  std::size_t n_times = 1;
  if (!f.empty() && f[0] == "drop") {
    fault.kind = Kind::kDrop;
    n_times = 2;
  } else if (!f.empty() && f[0] == "freeze-same") {
    fault.kind = Kind::kFreezeSame;
  } else if (!f.empty() && f[0] == "freeze-new") {
    fault.kind = Kind::kFreezeNew;
  } else if (!f.empty() && f[0] == "unplug") {
    fault.kind = Kind::kUnplug;
  } else {
    throw BadArgument(arg + ": allowed: drop:CAMS:T0:T1, freeze-same:CAM:T, freeze-new:CAM:T, " +
                      "unplug:CAMS:T");
  }
  if (f.size() != 2 + n_times) throw BadArgument(arg + ": wrong number of fields");
  for (const std::string& c : split(f[1], ',')) {
    if (c == "all") {
      fault.cameras.assign(kMaxRecordedCameras, true);
      continue;
    }
    const bool digits = !c.empty() && c.size() <= 2 && c.find_first_not_of("0123456789") == c.npos;
    const int i = digits ? std::stoi(c) : -1;
    if (i < 0 || i >= kMaxRecordedCameras)
      throw BadArgument(arg + ": camera '" + c + "'; allowed: 0 to 15 or all");
    fault.cameras[static_cast<std::size_t>(i)] = true;
  }
  fault.t0_s = parse_time(f[2], arg);
  fault.t1_s = n_times == 2 ? parse_time(f[3], arg) : fault.t0_s;
  if (fault.t1_s < fault.t0_s) throw BadArgument(arg + ": T1 before T0");
  return fault;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: cf_fault_recording IN OUT FAULT... (see the source's header)\n");
    return 2;
  }
  try {
    std::vector<Fault> faults;
    for (int i = 3; i < argc; ++i) faults.push_back(parse_fault(argv[i]));
    canefollow::capture::FrameRecordingReader in(argv[1]);
    canefollow::capture::FrameRecordingWriter out(argv[2]);
    // Per camera: the frame a freeze repeats (its last frame before the freeze).
    std::vector<FrameRecord> last(kMaxRecordedCameras);
    FrameRecord r;
    bool first = true;
    double t0_s = 0.0;
    std::vector<std::uint64_t> n_read(kMaxRecordedCameras, 0);
    std::vector<std::uint64_t> n_written(kMaxRecordedCameras, 0);
    std::vector<std::uint64_t> n_repeated(kMaxRecordedCameras, 0);
    while (in.next(r)) {
      if (first) t0_s = r.t_arrival_s;
      first = false;
      const double t_s = r.t_arrival_s - t0_s;
      const auto c = static_cast<std::size_t>(r.camera);
      ++n_read[c];
      bool keep = true;
      bool freeze_same = false;
      bool freeze_new = false;
      for (const Fault& f : faults) {
        if (!f.cameras[c]) continue;
        if (f.kind == Kind::kDrop && t_s >= f.t0_s && t_s < f.t1_s) keep = false;
        if (f.kind == Kind::kUnplug && t_s >= f.t0_s) keep = false;
        if (f.kind == Kind::kFreezeSame && t_s >= f.t0_s) freeze_same = true;
        if (f.kind == Kind::kFreezeNew && t_s >= f.t0_s) freeze_new = true;
      }
      if (!keep) continue;
      if ((freeze_same || freeze_new) && !last[c].jpeg.empty()) {
        FrameRecord repeat = last[c];
        repeat.t_arrival_s = r.t_arrival_s;
        if (freeze_new) {
          repeat.t_capture_s = r.t_capture_s;
          repeat.sequence = r.sequence;
        }
        out.write(repeat);
        ++n_written[c];
        ++n_repeated[c];
        continue;
      }
      out.write(r);
      ++n_written[c];
      last[c] = r;
    }
    out.close();
    for (std::size_t c = 0; c < n_read.size(); ++c) {
      if (n_read[c] == 0) continue;
      std::printf("camera %zu: %llu read, %llu written, %llu repeated\n", c,
                  static_cast<unsigned long long>(n_read[c]),
                  static_cast<unsigned long long>(n_written[c]),
                  static_cast<unsigned long long>(n_repeated[c]));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cf_fault_recording: %s\n", e.what());
    return 2;
  }
  return 0;
}
