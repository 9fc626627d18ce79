#pragma once
// A small MCAP writer after the MCAP format specification (major version 0, "MCAP0"):
//
//   <magic><Header><Data section: Schema, Channel, messages ..., DataEnd>
//   <Summary section: Schema..., Channel..., Statistics, ChunkIndex...>
//   <Summary Offset section><Footer><magic>
//
// Records are <opcode u8><content length u64><content>, little-endian. Schema and Channel
// records are written directly in the data section. Messages are either written there too
// (chunk_size_bytes 0: unindexed, readers stream the file) or gathered into uncompressed
// Chunk records of about chunk_size_bytes, each followed by one Message Index record per
// channel in it (log time and offset of each message), with a Chunk Index record per chunk
// in the summary: an indexed file that readers can seek in. The summary repeats the schemas
// and channels and holds the Statistics (counts, time range) and the Summary Offset records
// pointing at each group. DataEnd carries the CRC-32 of the data section, each Chunk the
// CRC-32 of its records, the Footer the CRC-32 of the summary.
//
// The writer never throws: a failed write leaves the stream's failbit set (ok() is false).
// Per message it does not allocate once its buffers have grown (the record buffer, the open
// chunk and its index entries are reused).
#include <cstdint>
#include <map>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace canefollow::mcap {

/// The record opcodes of the specification.
enum class Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

/// 0x89 'M' 'C' 'A' 'P' '0' '\r' '\n': the first and last 8 bytes of every file.
inline constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

/// CRC-32 (ISO-HDLC, as zlib: reflected polynomial 0xEDB88320, init and final xor
/// 0xFFFFFFFF), continued from `crc` (0 to start).
std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc = 0);

class Writer {
 public:
  /// Writes the magic and the Header record (`profile`: "ros2" for ROS 2 messages).
  /// `chunk_size_bytes` > 0: messages in chunks of about that size, indexed (see above).
  Writer(std::ostream& out, std::string_view profile, std::string_view library,
         std::size_t chunk_size_bytes = 0);
  ~Writer() = default;
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Writes a Schema record (closing the open chunk first); returns its id (1, 2, ...).
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);
  /// Writes a Channel record (closing the open chunk first); returns its id (1, 2, ...).
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic,
                            std::string_view message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  /// Writes a Message record on `channel_id` (from add_channel), its sequence the channel's
  /// count so far. Times are nanoseconds since the writer's epoch.
  void write_message(std::uint16_t channel_id, std::uint64_t log_time_ns,
                     std::uint64_t publish_time_ns, std::span<const std::uint8_t> data);
  /// Writes DataEnd, the summary, the summary offsets, the Footer and the magic. Further
  /// calls do nothing. The stream is not closed (the caller owns it).
  void close();

  bool ok() const { return out_.good(); }
  bool closed() const { return closed_; }
  std::uint64_t bytes_written() const { return offset_; }
  std::uint64_t message_count() const { return message_count_; }

 private:
  struct SchemaInfo {
    std::string name, encoding, data;
  };
  struct ChannelInfo {
    std::uint16_t schema_id = 0;
    std::string topic, encoding;
    std::map<std::string, std::string> metadata;
    std::uint64_t count = 0;
    std::vector<std::pair<std::uint64_t, std::uint64_t>> index;  // the open chunk's messages
  };
  struct ChunkIndex {
    std::uint64_t start_ns, end_ns, offset, length;
    std::vector<std::pair<std::uint16_t, std::uint64_t>> message_index_offsets;
    std::uint64_t message_index_length, records_size;
  };

  void put(const void* bytes, std::size_t n);  // to the stream, counting and CRC-ing
  void write_record(Opcode op, const std::vector<std::uint8_t>& content);
  void schema_content(std::uint16_t id, const SchemaInfo& s);
  void channel_content(std::uint16_t id, const ChannelInfo& c);
  void flush_chunk();  // writes the open chunk and its message indexes, if any

  std::ostream& out_;
  std::uint64_t offset_ = 0;
  std::uint32_t crc_ = 0;  // of the bytes since the last reset (data section, then summary)
  std::vector<std::uint8_t> buf_;
  std::vector<SchemaInfo> schemas_;
  std::vector<ChannelInfo> channels_;
  std::uint64_t message_count_ = 0;
  std::uint64_t start_ns_ = 0, end_ns_ = 0;
  std::size_t chunk_size_ = 0;
  std::vector<std::uint8_t> chunk_;  // the open chunk's records
  std::uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  std::vector<ChunkIndex> chunk_indexes_;
  bool closed_ = false;
};

}  // namespace canefollow::mcap
