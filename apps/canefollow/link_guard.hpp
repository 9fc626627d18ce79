#pragma once
// The end of a run whose serial link is gone for good (docs/link.md, "A lost link"): the
// serial base reconnects for safety.link_giveup_s; once it gives up, the cameras below report
// their end, so run_following stops at the next tick and sends its last command, which
// disables the wheels. The program then closes its output folder and exits 1 with
// SerialBase::loss_report() as its one line.
#include <fmt/format.h>

#include <string>
#include <vector>

#include "canefollow/backends/seam.hpp"
#include "canefollow/backends/serial_base.hpp"

namespace canefollow {

/// `Base`: SerialBase, or the simulator's SimBase (its link_stall events lose the link too).
template <class Base>
class EndWhenLinkGivenUp final : public CameraSource {
 public:
  EndWhenLinkGivenUp(CameraSource& cameras, const Base& base) : cameras_(cameras), base_(base) {}
  bool read(double t_s, std::vector<CameraFrame>& frames) override {
    if (base_.gave_up()) {
      frames.clear();
      return false;
    }
    return cameras_.read(t_s, frames);
  }

 private:
  CameraSource& cameras_;
  const Base& base_;
};

/// The port of a serial base that could not be opened at the start, as bad input (exit 2):
/// `what` names the option or key and its value.
inline std::string serial_open_error(const std::string& what, const SerialBase& base) {
  return fmt::format("{}: {}; allowed: a serial device or pty that can be opened", what,
                     base.port().last_error());
}

}  // namespace canefollow
