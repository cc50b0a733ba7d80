// $CABIN / $CABOUT lines: checksums, ranges, reassembly from arbitrary pieces, resynchronisation,
// and a seeded fuzz-like run over garbage that must neither crash nor grow the buffer.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "cab_io/cab_protocol.hpp"

using namespace cabsim::cab;

namespace {

std::vector<CabInFrame> decode_all(CabInDecoder& d, const std::string& bytes) {
  std::vector<CabInFrame> out;
  d.feed(bytes.data(), bytes.size(), [&](const CabInFrame& f) { out.push_back(f); });
  return out;
}

// A line with a correct checksum over an arbitrary payload.
std::string framed(const std::string& payload) {
  char hh[3];
  std::snprintf(hh, sizeof hh, "%02X", nmea_checksum(payload));
  return "$" + payload + "*" + hh;
}

LineError cabin_error(const std::string& line) {
  CabInFrame f;
  return parse_cabin(line, f);
}

}  // namespace

TEST(CabProtocol, ChecksumIsXorBetweenDollarAndStar) {
  // Computed by hand: the XOR of "CABIN,0,0,0,0,0,0,0".
  std::uint8_t x = 0;
  for (char c : std::string("CABIN,0,0,0,0,0,0,0")) x ^= static_cast<std::uint8_t>(c);
  EXPECT_EQ(nmea_checksum("CABIN,0,0,0,0,0,0,0"), x);
  const std::string line = encode_cabin(CabInFrame{});
  char expected[8];
  std::snprintf(expected, sizeof expected, "*%02X", x);
  EXPECT_EQ(line, std::string("$CABIN,0,0,0,0,0,0,0") + expected);
}

TEST(CabProtocol, CabinRoundTripsAtTheEndsOfEveryRange) {
  const CabInFrame frames[] = {
      {65535, -10000, 0, 10000, 0, -1, 0x3FF},
      {0, 10000, 10000, 0, 10000, 9, 0},
      {1234, -1, 5000, 1, 9999, 0, 0x201},
  };
  for (const CabInFrame& f : frames) {
    CabInFrame back;
    ASSERT_EQ(parse_cabin(encode_cabin(f), back), LineError::none) << encode_cabin(f);
    EXPECT_EQ(back, f);
  }
}

TEST(CabProtocol, CaboutRoundTrips) {
  const CabOutFrame f{65535, 1234, 2500, -1, 0x7F, -3500};
  CabOutFrame back;
  ASSERT_EQ(parse_cabout(encode_cabout(f), back), LineError::none);
  EXPECT_EQ(back, f);
  EXPECT_TRUE(encode_cabout(f).starts_with("$CABOUT,65535,1234,2500,-1,7F,-3500*"));
}

TEST(CabProtocol, RefusesEachKindOfBadLine) {
  EXPECT_EQ(cabin_error(framed("CABIN,1,0,0,0,0,0,0")), LineError::none);
  EXPECT_EQ(cabin_error("$CABIN,1,0,0,0,0,0,0"), LineError::no_checksum);
  std::string wrong = framed("CABIN,1,0,0,0,0,0,0");
  wrong.back() = wrong.back() == '0' ? '1' : '0';
  EXPECT_EQ(cabin_error(wrong), LineError::bad_checksum);
  // CONTRACT: upper-case digits. Find a line whose checksum has a letter and lower-case it.
  for (std::uint16_t seq = 0; seq < 256; ++seq) {
    std::string line = encode_cabin({seq});
    const std::string hh = line.substr(line.size() - 2);
    if (hh.find_first_of("ABCDEF") == std::string::npos) continue;
    EXPECT_EQ(cabin_error(line), LineError::none);
    for (std::size_t i = line.size() - 2; i < line.size(); ++i) line[i] = static_cast<char>(std::tolower(line[i]));
    EXPECT_EQ(cabin_error(line), LineError::bad_checksum) << line;
    break;
  }
  EXPECT_EQ(cabin_error(framed("CABOUT,1,0,0,0,0,0")), LineError::wrong_sentence);
  EXPECT_EQ(cabin_error(framed("CABINX,1,0,0,0,0,0,0")), LineError::wrong_sentence);
  EXPECT_EQ(cabin_error(framed("CABIN,1,0,0,0,0,0")), LineError::field_count);
  EXPECT_EQ(cabin_error(framed("CABIN,1,0,0,0,0,0,0,0")), LineError::field_count);
  EXPECT_EQ(cabin_error(framed("CABIN,1,,0,0,0,0,0")), LineError::bad_number);
  EXPECT_EQ(cabin_error(framed("CABIN,1,0x5,0,0,0,0,0")), LineError::bad_number);
  EXPECT_EQ(cabin_error(framed("CABIN,1,+5,0,0,0,0,0")), LineError::bad_number);
  EXPECT_EQ(cabin_error(framed("CABIN,1,0,0,0,0,0,G")), LineError::bad_number);
  EXPECT_EQ(cabin_error(framed("CABIN,65536,0,0,0,0,0,0")), LineError::out_of_range);
  EXPECT_EQ(cabin_error(framed("CABIN,1,-10001,0,0,0,0,0")), LineError::out_of_range);
  EXPECT_EQ(cabin_error(framed("CABIN,1,0,10001,0,0,0,0")), LineError::out_of_range);
  EXPECT_EQ(cabin_error(framed("CABIN,1,0,0,-1,0,0,0")), LineError::out_of_range);
  EXPECT_EQ(cabin_error(framed("CABIN,1,0,0,0,0,10,0")), LineError::out_of_range);
  EXPECT_EQ(cabin_error(framed("CABIN,1,0,0,0,0,-2,0")), LineError::out_of_range);
  EXPECT_EQ(cabin_error(framed("CABIN,1,0,0,0,0,0,400")), LineError::out_of_range);  // bit 10
  EXPECT_EQ(cabin_error(framed("CABIN,1,99999999999,0,0,0,0,0")), LineError::out_of_range);
}

TEST(CabProtocol, ReassemblesLinesSplitAtEveryByte) {
  std::string stream;
  for (int i = 0; i < 20; ++i) stream += encode_cabin({static_cast<std::uint16_t>(i), i * 100, i, 0, 0, 1, 2}) + "\r\n";
  CabInDecoder d;
  std::vector<CabInFrame> got;
  for (char c : stream) d.feed(&c, 1, [&](const CabInFrame& f) { got.push_back(f); });
  ASSERT_EQ(got.size(), 20u);
  EXPECT_EQ(got[19].steer, 1900);
  EXPECT_EQ(d.stats().lines_ok, 20u);
  EXPECT_EQ(d.stats().lines_bad, 0u);
  EXPECT_EQ(d.stats().seq_gaps, 0u);
}

TEST(CabProtocol, ResynchronisesAtDollarAfterTruncationAndNoise) {
  CabInDecoder d;
  const std::string good1 = encode_cabin({1, 0, 0, 0, 0, 1, 0});
  const std::string good2 = encode_cabin({2, 0, 0, 0, 0, 1, 0});
  // noise, a line cut short by the next '$', a good line, a line with only '\n', garbage
  const std::string bytes = "\x01\xff noise $CABIN,9,0,0" + good1 + "\r\n" + "junk*!!" + good2 + "\n";
  const auto frames = decode_all(d, bytes);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].seq, 1);
  EXPECT_EQ(frames[1].seq, 2);
  EXPECT_EQ(d.stats().lines_bad, 1u);
  EXPECT_EQ(d.stats().bad_by_reason[static_cast<int>(LineError::truncated)], 1u);
  EXPECT_GT(d.noise_bytes(), 0u);
}

TEST(CabProtocol, HugeLineIsDroppedWithinTheFixedBuffer) {
  CabInDecoder d;
  std::string huge = "$CABIN," + std::string(1'000'000, '7');
  const auto none = decode_all(d, huge);
  EXPECT_TRUE(none.empty());
  EXPECT_LE(d.buffered(), LineAssembler::kCapacity);
  // the rest of the huge line ends; the next line is read normally
  const auto frames = decode_all(d, "7777*00\r\n" + encode_cabin({5, 1, 2, 3, 4, 5, 6}) + "\r\n");
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].seq, 5);
  EXPECT_EQ(d.stats().bad_by_reason[static_cast<int>(LineError::too_long)], 1u);
  EXPECT_EQ(d.stats().lines_bad, 1u);
}

TEST(CabProtocol, CountsSequenceGapsAcrossTheWrap) {
  CabInDecoder d;
  std::string bytes;
  for (std::uint32_t s : {65533u, 65534u, 65535u, 0u, 1u, 2u}) bytes += encode_cabin({static_cast<std::uint16_t>(s)}) + "\r\n";
  decode_all(d, bytes);
  EXPECT_EQ(d.stats().seq_gaps, 0u) << "65535 -> 0 is the wrap, not a gap";
  decode_all(d, encode_cabin({5}) + "\r\n" + encode_cabin({5}) + "\r\n" + encode_cabin({6}) + "\r\n");
  EXPECT_EQ(d.stats().seq_gaps, 2u) << "2 -> 5 skips, 5 -> 5 repeats";
  EXPECT_EQ(d.stats().lines_ok, 9u);
}

TEST(CabProtocol, FuzzedStreamNeverCrashesAndKeepsEveryIntactLine) {
  // Seeded: the same bytes every run. Random garbage, valid lines, and valid lines with one byte
  // flipped; every intact line must come out, no flipped one may (the XOR checksum catches
  // every single-byte change), and the buffer stays within its capacity throughout.
  std::mt19937 rng(20240611);
  std::uniform_int_distribution<int> byte(0, 255), kind(0, 9), len(0, 300), range(-10000, 10000);
  CabInDecoder d;
  std::uint64_t intact = 0, flipped = 0;
  std::uint64_t decoded = 0;
  std::uint16_t seq = 0;
  for (int round = 0; round < 20000; ++round) {
    std::string chunk;
    const int k = kind(rng);
    if (k < 3) {
      for (int i = len(rng); i > 0; --i) chunk += static_cast<char>(byte(rng));
      chunk += '\n';  // so garbage cannot swallow the next line (a '$' in it opens a line)
    } else {
      CabInFrame f{seq++, range(rng), std::abs(range(rng)), std::abs(range(rng)), std::abs(range(rng)),
                   std::abs(range(rng)) % 11 - 1, static_cast<std::uint16_t>(std::abs(range(rng)) & 0x3FF)};
      std::string line = encode_cabin(f);
      if (k < 5) {
        const std::size_t at = 1 + static_cast<std::size_t>(byte(rng)) % (line.size() - 1);
        char c;
        do c = static_cast<char>(byte(rng));
        while (c == line[at] || c == '$' || c == '\r' || c == '\n');
        line[at] = c;
        ++flipped;
      } else {
        ++intact;
      }
      chunk += line + "\r\n";
    }
    // deliver in random pieces
    std::size_t at = 0;
    while (at < chunk.size()) {
      const std::size_t n = std::min(chunk.size() - at, static_cast<std::size_t>(1 + byte(rng) % 40));
      d.feed(chunk.data() + at, n, [&](const CabInFrame&) { ++decoded; });
      at += n;
      ASSERT_LE(d.buffered(), LineAssembler::kCapacity);
    }
  }
  EXPECT_EQ(decoded, intact);
  EXPECT_EQ(d.stats().lines_ok, intact);
  EXPECT_GE(d.stats().lines_bad, flipped);
  EXPECT_GT(intact, 5000u);
}
