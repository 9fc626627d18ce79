// The record framing of the MCAP writer against the MCAP specification (website/docs/spec of
// the MCAP project): the magic, each record's opcode and uint64 length, the fields of the
// Header and Message records byte by byte, the order of the sections and the offsets and
// CRCs that the DataEnd and Footer records carry. The independent reader (@mcap/core in
// tools/mcap-check, CTest mcap_node_check) reads a whole run back.
#include "canefollow/mcap/mcap_writer.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

namespace canefollow::mcap {
namespace {

std::uint64_t le(const std::string& s, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i)
    v |= static_cast<std::uint64_t>(static_cast<std::uint8_t>(s[at + i])) << (8 * i);
  return v;
}

struct Rec {
  std::uint8_t op;
  std::size_t at;     // offset of the opcode
  std::uint64_t len;  // content length
};

// Walks the records between the magics; fails the test on a length past the end.
std::vector<Rec> records(const std::string& f) {
  std::vector<Rec> out;
  std::size_t at = 8;
  while (at + 9 <= f.size() - 8) {
    const Rec r{static_cast<std::uint8_t>(f[at]), at, le(f, at + 1, 8)};
    EXPECT_LE(at + 9 + r.len, f.size() - 8) << "record at " << at << " runs past the end";
    out.push_back(r);
    at += 9 + r.len;
  }
  EXPECT_EQ(at, f.size() - 8) << "records do not end at the trailing magic";
  return out;
}

std::string write_small_file() {
  std::ostringstream os;
  Writer w(os, "ros2", "t");
  const std::uint16_t s = w.add_schema("a/msg/B", "ros2msg", "int32 x\n");
  const std::uint16_t c = w.add_channel(s, "/b", "cdr", {{"k", "v"}});
  const std::uint8_t data[] = {0xAA, 0xBB, 0xCC};
  w.write_message(c, 2'000'000'000ULL, 2'000'000'001ULL, data);
  w.write_message(c, 1'000'000'000ULL, 1'000'000'000ULL, data);  // out of order: stats still span
  w.close();
  w.close();  // a second close writes nothing
  return os.str();
}

TEST(Crc32, CheckValue) {
  // The CRC-32/ISO-HDLC catalogue check value: crc("123456789") = 0xCBF43926.
  const std::string s = "123456789";
  EXPECT_EQ(crc32({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()}), 0xCBF43926u);
  // Continuing over two halves equals one pass.
  const auto* p = reinterpret_cast<const std::uint8_t*>(s.data());
  EXPECT_EQ(crc32({p + 4, 5}, crc32({p, 4})), 0xCBF43926u);
}

TEST(Crc32, LongInputTakesTheEightByteSteps) {
  // 43 bytes: five 8-byte steps and three single bytes. zlib's crc32 of this sentence is
  // 0x414FA339 (the value commonly quoted for it, e.g. by Python's zlib.crc32).
  const std::string s = "The quick brown fox jumps over the lazy dog";
  const auto* p = reinterpret_cast<const std::uint8_t*>(s.data());
  EXPECT_EQ(crc32({p, s.size()}), 0x414FA339u);
  // Any split gives the same CRC as one pass.
  for (std::size_t k = 0; k <= s.size(); ++k)
    EXPECT_EQ(crc32({p + k, s.size() - k}, crc32({p, k})), 0x414FA339u) << k;
}

TEST(McapWriter, MagicAndHeaderBytes) {
  const std::string f = write_small_file();
  const std::string magic("\x89MCAP0\r\n", 8);
  ASSERT_GE(f.size(), 16u);
  EXPECT_EQ(f.substr(0, 8), magic);
  EXPECT_EQ(f.substr(f.size() - 8), magic);
  // Header: opcode 0x01, length 13 = (4 + 4 "ros2") + (4 + 1 "t").
  const std::string header("\x01\x0D\0\0\0\0\0\0\0\x04\0\0\0ros2\x01\0\0\0t", 9 + 13);
  EXPECT_EQ(f.substr(8, header.size()), header);
}

TEST(McapWriter, RecordOrderAndLengths) {
  const std::string f = write_small_file();
  const std::vector<Rec> r = records(f);
  std::vector<int> ops;
  for (const Rec& x : r) ops.push_back(x.op);
  // Header, Schema, Channel, 2 x Message, DataEnd | Schema, Channel, Statistics |
  // 3 x SummaryOffset | Footer.
  EXPECT_EQ(ops, (std::vector<int>{0x01, 0x03, 0x04, 0x05, 0x05, 0x0F, 0x03, 0x04, 0x0B, 0x0E, 0x0E,
                                   0x0E, 0x02}));
  ASSERT_EQ(r.size(), 13u);
  // Schema: id 2 + name 4+7 + encoding 4+7 + data 4+8.
  EXPECT_EQ(r[1].len, 2u + 11u + 11u + 12u);
  // Channel: id 2 + schema 2 + topic 4+2 + encoding 4+3 + metadata 4 + (4+1 + 4+1).
  EXPECT_EQ(r[2].len, 2u + 2u + 6u + 7u + 4u + 10u);
  // Message: channel 2 + sequence 4 + two times 8 + 3 data bytes.
  EXPECT_EQ(r[3].len, 25u);
  EXPECT_EQ(le(f, r[3].at + 9, 2), 1u);                 // channel id
  EXPECT_EQ(le(f, r[3].at + 11, 4), 0u);                // sequence
  EXPECT_EQ(le(f, r[3].at + 15, 8), 2'000'000'000ULL);  // log_time
  EXPECT_EQ(le(f, r[3].at + 23, 8), 2'000'000'001ULL);  // publish_time
  EXPECT_EQ(static_cast<std::uint8_t>(f[r[3].at + 31]), 0xAA);
  EXPECT_EQ(le(f, r[4].at + 11, 4), 1u);  // the second message's sequence
  EXPECT_EQ(r[5].len, 4u);                // DataEnd: the CRC alone
  EXPECT_EQ(r[12].len, 20u);              // Footer: two offsets and a CRC
}

TEST(McapWriter, OffsetsAndCrcs) {
  const std::string f = write_small_file();
  const std::vector<Rec> r = records(f);
  ASSERT_EQ(r.size(), 13u);
  const auto* b = reinterpret_cast<const std::uint8_t*>(f.data());
  // DataEnd's CRC: of every byte before the DataEnd record.
  EXPECT_EQ(le(f, r[5].at + 9, 4), crc32({b, r[5].at}));
  const Rec& footer = r[12];
  const std::uint64_t summary_start = le(f, footer.at + 9, 8);
  const std::uint64_t summary_offset_start = le(f, footer.at + 17, 8);
  EXPECT_EQ(summary_start, r[6].at);
  EXPECT_EQ(summary_offset_start, r[9].at);
  // The summary CRC: from the summary's start through the footer's summary_offset_start.
  EXPECT_EQ(le(f, footer.at + 25, 4), crc32({b + summary_start, footer.at + 25 - summary_start}));
  // Each Summary Offset: the group's opcode, start and length.
  EXPECT_EQ(static_cast<std::uint8_t>(f[r[9].at + 9]), 0x03);
  EXPECT_EQ(le(f, r[9].at + 10, 8), r[6].at);
  EXPECT_EQ(le(f, r[9].at + 18, 8), 9u + r[6].len);
  EXPECT_EQ(static_cast<std::uint8_t>(f[r[11].at + 9]), 0x0B);
  EXPECT_EQ(le(f, r[11].at + 10, 8), r[8].at);
}

TEST(McapWriter, StatisticsCountAndSpan) {
  const std::string f = write_small_file();
  const std::vector<Rec> r = records(f);
  ASSERT_EQ(r.size(), 13u);
  const std::size_t s = r[8].at + 9;
  EXPECT_EQ(le(f, s, 8), 2u);                     // message_count
  EXPECT_EQ(le(f, s + 8, 2), 1u);                 // schema_count
  EXPECT_EQ(le(f, s + 10, 4), 1u);                // channel_count
  EXPECT_EQ(le(f, s + 14, 4), 0u);                // attachments
  EXPECT_EQ(le(f, s + 18, 4), 0u);                // metadata
  EXPECT_EQ(le(f, s + 22, 4), 0u);                // chunks
  EXPECT_EQ(le(f, s + 26, 8), 1'000'000'000ULL);  // message_start_time: the earliest
  EXPECT_EQ(le(f, s + 34, 8), 2'000'000'000ULL);  // message_end_time: the latest
  EXPECT_EQ(le(f, s + 42, 4), 10u);               // channel_message_counts: one entry
  EXPECT_EQ(le(f, s + 46, 2), 1u);
  EXPECT_EQ(le(f, s + 48, 8), 2u);
}

// Chunked: chunk_size_bytes 1 closes a chunk after every message, so two messages give two
// chunks, each followed by its channel's Message Index, and two Chunk Index records.
TEST(McapWriter, ChunksWithTheirIndexes) {
  std::ostringstream os;
  Writer w(os, "ros2", "t", 1);
  const std::uint16_t s = w.add_schema("a/msg/B", "ros2msg", "int32 x\n");
  const std::uint16_t c = w.add_channel(s, "/b", "cdr");
  const std::uint8_t data[] = {0xAA, 0xBB, 0xCC};
  w.write_message(c, 5, 5, data);
  w.write_message(c, 7, 7, data);
  w.close();
  const std::string f = os.str();
  const std::vector<Rec> r = records(f);
  std::vector<int> ops;
  for (const Rec& x : r) ops.push_back(x.op);
  // Header, Schema, Channel, (Chunk, MessageIndex) x 2, DataEnd | Schema, Channel, Statistics,
  // ChunkIndex x 2 | SummaryOffset x 4 | Footer.
  ASSERT_EQ(ops, (std::vector<int>{0x01, 0x03, 0x04, 0x06, 0x07, 0x06, 0x07, 0x0F, 0x03, 0x04, 0x0B,
                                   0x08, 0x08, 0x0E, 0x0E, 0x0E, 0x0E, 0x02}));
  const auto* b = reinterpret_cast<const std::uint8_t*>(f.data());
  // The first chunk: times 5..5, 34 bytes of records (one Message record: 9 + 25), their CRC,
  // compression "" (a zero length), the records' uint64 length, then the Message record.
  const std::size_t k = r[3].at + 9;
  EXPECT_EQ(le(f, k, 8), 5u);
  EXPECT_EQ(le(f, k + 8, 8), 5u);
  EXPECT_EQ(le(f, k + 16, 8), 34u);
  EXPECT_EQ(le(f, k + 28, 4), 0u);
  EXPECT_EQ(le(f, k + 32, 8), 34u);
  EXPECT_EQ(le(f, k + 24, 4), crc32({b + k + 40, 34}));
  EXPECT_EQ(static_cast<std::uint8_t>(f[k + 40]), 0x05);
  EXPECT_EQ(r[3].len, 40u + 34u);
  // Its Message Index: channel 1, one (log time 5, offset 0) entry.
  const std::size_t m = r[4].at + 9;
  EXPECT_EQ(le(f, m, 2), 1u);
  EXPECT_EQ(le(f, m + 2, 4), 16u);
  EXPECT_EQ(le(f, m + 6, 8), 5u);
  EXPECT_EQ(le(f, m + 14, 8), 0u);
  // The second Chunk Index points at the second chunk and its Message Index.
  const std::size_t x = r[12].at + 9;
  EXPECT_EQ(le(f, x, 8), 7u);                             // start time
  EXPECT_EQ(le(f, x + 8, 8), 7u);                         // end time
  EXPECT_EQ(le(f, x + 16, 8), r[5].at);                   // chunk offset
  EXPECT_EQ(le(f, x + 24, 8), 9u + r[5].len);             // chunk length
  EXPECT_EQ(le(f, x + 32, 4), 10u);                       // one map entry
  EXPECT_EQ(le(f, x + 36, 2), 1u);                        // channel 1 ->
  EXPECT_EQ(le(f, x + 38, 8), r[6].at);                   // its Message Index
  EXPECT_EQ(le(f, x + 46, 8), 9u + r[6].len);             // message index length
  EXPECT_EQ(le(f, x + 54, 4), 0u);                        // compression ""
  EXPECT_EQ(le(f, x + 58, 8), 34u);                       // compressed size
  EXPECT_EQ(le(f, x + 66, 8), 34u);                       // uncompressed size
  EXPECT_EQ(le(f, r[10].at + 9 + 22, 4), 2u);             // Statistics: 2 chunks
  EXPECT_EQ(le(f, r[7].at + 9, 4), crc32({b, r[7].at}));  // DataEnd CRC
}

TEST(McapWriter, UnknownChannelIsIgnored) {
  std::ostringstream os;
  Writer w(os, "", "");
  const std::uint8_t d[] = {1};
  w.write_message(7, 0, 0, d);
  EXPECT_EQ(w.message_count(), 0u);
  w.close();
  EXPECT_TRUE(w.ok());
}

}  // namespace
}  // namespace canefollow::mcap
