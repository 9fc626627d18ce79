#include "canefollow/mcap/mcap_writer.hpp"

#include <array>
#include <cstring>

namespace canefollow::mcap {
namespace {

// Slicing-by-8 (eight bytes a step; tables[0] is the classic byte-wise table): the CRC
// runs over every byte the recorder writes, so it is kept fast.
using CrcTables = std::array<std::array<std::uint32_t, 256>, 8>;
constexpr CrcTables make_crc_tables() {
  CrcTables t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) != 0 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[0][i] = c;
  }
  for (std::size_t k = 1; k < 8; ++k)
    for (std::size_t i = 0; i < 256; ++i) t[k][i] = (t[k - 1][i] >> 8) ^ t[0][t[k - 1][i] & 0xFFu];
  return t;
}
constexpr CrcTables kCrc = make_crc_tables();

// Little-endian appends to a record's content.
void le(std::vector<std::uint8_t>& b, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void u8(std::vector<std::uint8_t>& b, std::uint8_t v) {
  b.push_back(v);
}
void u16(std::vector<std::uint8_t>& b, std::uint16_t v) {
  le(b, v, 2);
}
void u32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  le(b, v, 4);
}
void u64(std::vector<std::uint8_t>& b, std::uint64_t v) {
  le(b, v, 8);
}
void str(std::vector<std::uint8_t>& b, std::string_view s) {
  u32(b, static_cast<std::uint32_t>(s.size()));
  b.insert(b.end(), s.begin(), s.end());
}
// Map<string, string>: a uint32 byte length, then the entries.
void str_map(std::vector<std::uint8_t>& b, const std::map<std::string, std::string>& m) {
  std::size_t n = 0;
  for (const auto& [k, v] : m) n += 8 + k.size() + v.size();
  u32(b, static_cast<std::uint32_t>(n));
  for (const auto& [k, v] : m) {
    str(b, k);
    str(b, v);
  }
}

}  // namespace

std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc) {
  std::uint32_t c = crc ^ 0xFFFFFFFFu;
  const std::uint8_t* p = bytes.data();
  std::size_t n = bytes.size();
  for (; n >= 8; n -= 8, p += 8) {
    std::uint32_t lo = 0, hi = 0;
    std::memcpy(&lo, p, 4);  // little-endian host (cdr.hpp checks)
    std::memcpy(&hi, p + 4, 4);
    lo ^= c;
    c = kCrc[7][lo & 0xFFu] ^ kCrc[6][(lo >> 8) & 0xFFu] ^ kCrc[5][(lo >> 16) & 0xFFu] ^
        kCrc[4][lo >> 24] ^ kCrc[3][hi & 0xFFu] ^ kCrc[2][(hi >> 8) & 0xFFu] ^
        kCrc[1][(hi >> 16) & 0xFFu] ^ kCrc[0][hi >> 24];
  }
  for (; n > 0; --n, ++p) c = kCrc[0][(c ^ *p) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

Writer::Writer(std::ostream& out, std::string_view profile, std::string_view library,
               std::size_t chunk_size_bytes)
    : out_(out), chunk_size_(chunk_size_bytes) {
  buf_.reserve(4096);
  chunk_.reserve(chunk_size_ + (chunk_size_ / 4));
  put(kMagic, sizeof kMagic);
  buf_.clear();
  str(buf_, profile);
  str(buf_, library);
  write_record(Opcode::kHeader, buf_);
}

void Writer::put(const void* bytes, std::size_t n) {
  out_.write(static_cast<const char*>(bytes), static_cast<std::streamsize>(n));
  crc_ = crc32({static_cast<const std::uint8_t*>(bytes), n}, crc_);
  offset_ += n;
}

void Writer::write_record(Opcode op, const std::vector<std::uint8_t>& content) {
  std::uint8_t head[9];
  head[0] = static_cast<std::uint8_t>(op);
  const std::uint64_t n = content.size();
  for (int i = 0; i < 8; ++i) head[1 + i] = static_cast<std::uint8_t>(n >> (8 * i));
  put(head, sizeof head);
  put(content.data(), content.size());
}

void Writer::schema_content(std::uint16_t id, const SchemaInfo& s) {
  buf_.clear();
  u16(buf_, id);
  str(buf_, s.name);
  str(buf_, s.encoding);
  str(buf_, s.data);  // uint32 length-prefixed bytes: the same framing as a string
}

void Writer::channel_content(std::uint16_t id, const ChannelInfo& c) {
  buf_.clear();
  u16(buf_, id);
  u16(buf_, c.schema_id);
  str(buf_, c.topic);
  str(buf_, c.encoding);
  str_map(buf_, c.metadata);
}

std::uint16_t Writer::add_schema(std::string_view name, std::string_view encoding,
                                 std::string_view data) {
  flush_chunk();
  schemas_.push_back({std::string(name), std::string(encoding), std::string(data)});
  const auto id = static_cast<std::uint16_t>(schemas_.size());  // ids start at 1 (0: none)
  schema_content(id, schemas_.back());
  write_record(Opcode::kSchema, buf_);
  return id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, std::string_view topic,
                                  std::string_view message_encoding,
                                  const std::map<std::string, std::string>& metadata) {
  flush_chunk();
  channels_.push_back(
      {schema_id, std::string(topic), std::string(message_encoding), metadata, 0, {}});
  const auto id = static_cast<std::uint16_t>(channels_.size());
  channel_content(id, channels_.back());
  write_record(Opcode::kChannel, buf_);
  return id;
}

void Writer::write_message(std::uint16_t channel_id, std::uint64_t log_time_ns,
                           std::uint64_t publish_time_ns, std::span<const std::uint8_t> data) {
  if (closed_ || channel_id == 0 || channel_id > channels_.size()) return;
  ChannelInfo& ch = channels_[channel_id - 1u];
  // The fixed fields (channel_id u16, sequence u32, log_time u64, publish_time u64) behind the
  // record head, then the data as it is: no copy of the payload.
  std::uint8_t head[9 + 22];
  const std::uint64_t n = 22 + data.size();
  head[0] = static_cast<std::uint8_t>(Opcode::kMessage);
  auto put_le = [&head](int at, std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) head[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  };
  put_le(1, n, 8);
  put_le(9, channel_id, 2);
  put_le(11, static_cast<std::uint32_t>(ch.count), 4);
  put_le(15, log_time_ns, 8);
  put_le(23, publish_time_ns, 8);
  if (chunk_size_ == 0) {
    put(head, sizeof head);
    put(data.data(), data.size());
  } else {
    if (chunk_.empty() || log_time_ns < chunk_start_ns_) chunk_start_ns_ = log_time_ns;
    if (chunk_.empty() || log_time_ns > chunk_end_ns_) chunk_end_ns_ = log_time_ns;
    ch.index.emplace_back(log_time_ns, chunk_.size());
    chunk_.insert(chunk_.end(), head, head + sizeof head);
    chunk_.insert(chunk_.end(), data.begin(), data.end());
  }
  ++ch.count;
  if (message_count_ == 0 || log_time_ns < start_ns_) start_ns_ = log_time_ns;
  if (message_count_ == 0 || log_time_ns > end_ns_) end_ns_ = log_time_ns;
  ++message_count_;
  if (chunk_size_ > 0 && chunk_.size() >= chunk_size_) flush_chunk();
}

void Writer::flush_chunk() {
  if (chunk_.empty()) return;
  ChunkIndex ix{chunk_start_ns_, chunk_end_ns_, offset_, 0, {}, 0, chunk_.size()};
  // Chunk: start and end time, uncompressed size and CRC, compression "" (none), then the
  // records as a uint64 length-prefixed byte string, written from the buffer as they are.
  buf_.clear();
  u64(buf_, chunk_start_ns_);
  u64(buf_, chunk_end_ns_);
  u64(buf_, chunk_.size());
  u32(buf_, crc32(chunk_));
  str(buf_, "");
  u64(buf_, chunk_.size());
  std::uint8_t head[9];
  head[0] = static_cast<std::uint8_t>(Opcode::kChunk);
  const std::uint64_t n = buf_.size() + chunk_.size();
  for (int i = 0; i < 8; ++i) head[1 + i] = static_cast<std::uint8_t>(n >> (8 * i));
  put(head, sizeof head);
  put(buf_.data(), buf_.size());
  put(chunk_.data(), chunk_.size());
  ix.length = offset_ - ix.offset;
  // A Message Index per channel in the chunk: (log time, offset in the records) of each.
  const std::uint64_t index_start = offset_;
  for (std::size_t i = 0; i < channels_.size(); ++i) {
    auto& entries = channels_[i].index;
    if (entries.empty()) continue;
    ix.message_index_offsets.emplace_back(static_cast<std::uint16_t>(i + 1), offset_);
    buf_.clear();
    u16(buf_, static_cast<std::uint16_t>(i + 1));
    u32(buf_, static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, at] : entries) {
      u64(buf_, t);
      u64(buf_, at);
    }
    write_record(Opcode::kMessageIndex, buf_);
    entries.clear();
  }
  ix.message_index_length = offset_ - index_start;
  chunk_indexes_.push_back(std::move(ix));
  chunk_.clear();
}

void Writer::close() {
  if (closed_) return;
  closed_ = true;
  flush_chunk();
  // DataEnd: the CRC of everything before it (magic included).
  buf_.clear();
  u32(buf_, crc_);
  write_record(Opcode::kDataEnd, buf_);

  // The summary, grouped by opcode; its CRC runs from here through the footer's
  // summary_offset_start.
  crc_ = 0;
  const std::uint64_t summary_start = offset_;
  struct Group {
    Opcode op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  if (!schemas_.empty()) {
    const std::uint64_t start = offset_;
    for (std::size_t i = 0; i < schemas_.size(); ++i) {
      schema_content(static_cast<std::uint16_t>(i + 1), schemas_[i]);
      write_record(Opcode::kSchema, buf_);
    }
    groups.push_back({Opcode::kSchema, start, offset_ - start});
  }
  if (!channels_.empty()) {
    const std::uint64_t start = offset_;
    for (std::size_t i = 0; i < channels_.size(); ++i) {
      channel_content(static_cast<std::uint16_t>(i + 1), channels_[i]);
      write_record(Opcode::kChannel, buf_);
    }
    groups.push_back({Opcode::kChannel, start, offset_ - start});
  }
  {
    const std::uint64_t start = offset_;
    buf_.clear();
    u64(buf_, message_count_);
    u16(buf_, static_cast<std::uint16_t>(schemas_.size()));
    u32(buf_, static_cast<std::uint32_t>(channels_.size()));
    u32(buf_, 0);  // attachments
    u32(buf_, 0);  // metadata
    u32(buf_, static_cast<std::uint32_t>(chunk_indexes_.size()));
    u64(buf_, start_ns_);
    u64(buf_, end_ns_);
    u32(buf_, static_cast<std::uint32_t>(channels_.size() * 10));  // Map<uint16, uint64>
    for (std::size_t i = 0; i < channels_.size(); ++i) {
      u16(buf_, static_cast<std::uint16_t>(i + 1));
      u64(buf_, channels_[i].count);
    }
    write_record(Opcode::kStatistics, buf_);
    groups.push_back({Opcode::kStatistics, start, offset_ - start});
  }
  if (!chunk_indexes_.empty()) {
    const std::uint64_t start = offset_;
    for (const ChunkIndex& ix : chunk_indexes_) {
      buf_.clear();
      u64(buf_, ix.start_ns);
      u64(buf_, ix.end_ns);
      u64(buf_, ix.offset);
      u64(buf_, ix.length);
      u32(buf_, static_cast<std::uint32_t>(ix.message_index_offsets.size() * 10));
      for (const auto& [id, at] : ix.message_index_offsets) {
        u16(buf_, id);
        u64(buf_, at);
      }
      u64(buf_, ix.message_index_length);
      str(buf_, "");
      u64(buf_, ix.records_size);  // compressed size: the same, uncompressed
      u64(buf_, ix.records_size);
      write_record(Opcode::kChunkIndex, buf_);
    }
    groups.push_back({Opcode::kChunkIndex, start, offset_ - start});
  }
  const std::uint64_t summary_offset_start = offset_;
  for (const Group& g : groups) {
    buf_.clear();
    u8(buf_, static_cast<std::uint8_t>(g.op));
    u64(buf_, g.start);
    u64(buf_, g.length);
    write_record(Opcode::kSummaryOffset, buf_);
  }
  // Footer: the CRC covers its opcode, length and the two offsets, then comes the CRC itself.
  std::uint8_t head[9 + 16];
  head[0] = static_cast<std::uint8_t>(Opcode::kFooter);
  auto put_le = [&head](int at, std::uint64_t v) {
    for (int i = 0; i < 8; ++i) head[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  };
  put_le(1, 20);
  put_le(9, summary_start);
  put_le(17, summary_offset_start);
  put(head, sizeof head);
  const std::uint32_t summary_crc = crc_;
  std::uint8_t crc_bytes[4];
  for (int i = 0; i < 4; ++i) crc_bytes[i] = static_cast<std::uint8_t>(summary_crc >> (8 * i));
  put(crc_bytes, sizeof crc_bytes);
  put(kMagic, sizeof kMagic);
  out_.flush();
}

}  // namespace canefollow::mcap
