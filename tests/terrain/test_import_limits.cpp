// Regressions of issue 22: small or strange files that crashed, hung or asked for huge work or
// memory. Each is refused with the file, the place where it has one, and the limit.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "import_test_util.hpp"
#include "sim/core/crc32.hpp"
#include "sim/terrain/heightmap.hpp"
#include "sim/terrain/import_crg.hpp"
#include "sim/terrain/import_rdf.hpp"
#include "sim/terrain/import_vrml.hpp"
#include "sim/terrain/static_surface.hpp"

using namespace cabsim::terrain;
using import_test::expect_refused;
using import_test::read_bytes;
using import_test::seconds_of;
using import_test::temp_path;
using import_test::write_text;

namespace {
const std::string kQuad = "Shape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0, 1 0 0, 1 0 1, 0 0 1] } coordIndex [0 1 2 3 -1] } }";

// A PNG chunk: length, type, data, CRC over type and data.
std::string png_chunk(const char* type, const std::string& data) {
  std::string c;
  const auto n = static_cast<std::uint32_t>(data.size());
  for (int s = 24; s >= 0; s -= 8) c += static_cast<char>((n >> s) & 0xff);
  const std::string body = std::string(type, 4) + data;
  c += body;
  const std::uint32_t crc = cabsim::crc32_ieee(body.data(), body.size());
  for (int s = 24; s >= 0; s -= 8) c += static_cast<char>((crc >> s) & 0xff);
  return c;
}
std::string be32(std::uint32_t v) {
  std::string s;
  for (int k = 24; k >= 0; k -= 8) s += static_cast<char>((v >> k) & 0xff);
  return s;
}
}  // namespace

// Transform in Transform ... 200 000 deep overflowed the parser's stack (SIGSEGV).
TEST(ImportLimits, DeeplyNestedVrmlIsRefusedNotACrash) {
  std::string text = "#VRML V2.0 utf8\n";
  const int depth = 200000;
  for (int i = 0; i < depth; ++i) text += "Transform { children ";
  text += kQuad;
  for (int i = 0; i < depth; ++i) text += " }";
  const auto f = write_text("deep.wrl", text + "\n");
  expect_refused([&] { load_vrml(f); }, f, 2, "nodes nested deeper than 256");
}

// Each level USEs the one before twice: 2^40 nodes from a 1 KB file hung the builder.
TEST(ImportLimits, DefUseDoublingIsBounded) {
  std::string text = "#VRML V2.0 utf8\n" + kQuad + "\nDEF L0 Group { }\n";
  for (int i = 1; i <= 40; ++i)
    text += "DEF L" + std::to_string(i) + " Group { children [ USE L" + std::to_string(i - 1) + " USE L" +
            std::to_string(i - 1) + " ] }\n";
  const auto f = write_text("doubling.wrl", text);
  const double s = seconds_of([&] { expect_refused([&] { load_vrml(f); }, f, 0, "nodes with its USE copies (the limit)"); });
  EXPECT_LT(s, 10.0);
}

// A non-convex face of 100 000 corners took ear clipping 30 s and more.
TEST(ImportLimits, HugeNonConvexFaceIsRefusedQuickly) {
  std::string points, index;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * 3.141592653589793 * i / n, r = i % 2 ? 1.0 : 0.5;  // a star: not convex
    points += std::to_string(r * std::cos(a)) + " 0 " + std::to_string(r * std::sin(a)) + ",";
    index += std::to_string(i) + " ";
  }
  const auto f = write_text("star.wrl", "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet {\nconvex FALSE\ncoord Coordinate { point [" +
                                            points + "] }\ncoordIndex [" + index + "-1] } }\n");
  const double s = seconds_of([&] { expect_refused([&] { load_vrml(f); }, f, 5, "more than the limit of 1024"); });
  EXPECT_LT(s, 10.0);
}

// 140 MiB of blanks in 140 KB of gzip; the reader inflated all of it (a 1 MB file made 2.1 GB).
TEST(ImportLimits, GzipBombIsRefusedAtTheInflateLimit) {
  // One gzip member of 1 MiB of blanks, written 140 times: gzip files may hold many members.
  const std::string blanks(1 << 20, ' ');
  std::vector<Bytef> member(compressBound(static_cast<uLong>(blanks.size())) + 64);
  z_stream z{};
  ASSERT_EQ(deflateInit2(&z, 9, Z_DEFLATED, 15 + 16, 9, Z_DEFAULT_STRATEGY), Z_OK);
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(blanks.data()));
  z.avail_in = static_cast<uInt>(blanks.size());
  z.next_out = member.data();
  z.avail_out = static_cast<uInt>(member.size());
  ASSERT_EQ(deflate(&z, Z_FINISH), Z_STREAM_END);
  member.resize(z.total_out);
  deflateEnd(&z);
  const auto f = temp_path("bomb.wrl.gz");
  {
    std::ofstream out(f, std::ios::binary);
    for (int i = 0; i < 140; ++i) out.write(reinterpret_cast<const char*>(member.data()), static_cast<std::streamsize>(member.size()));
  }
  EXPECT_LT(std::filesystem::file_size(f), 2u << 20);
  expect_refused([&] { load_vrml(f); }, f, 0, "inflates to more than the limit of 128.0 MiB");
  std::filesystem::remove(f);
}

// 100 000 copies of one triangle: the grid's per-cell counts passed 2^32, the index array was
// sized from the wrapped count and written past its end.
TEST(ImportLimits, OverlappingRoadTrianglesAreRefusedNotAHeapOverflow) {
  std::string text = "[UNITS]\nLENGTH = 'meter'\nFORCE = 'newton'\nANGLE = 'radian'\nMASS = 'kg'\nTIME = 'sec'\n"
                     "[MODEL]\nMETHOD = '3D'\n[NODES]\nNUMBER_OF_NODES = 3\n{ node x_value y_value z_value }\n"
                     "1 0 0 0\n2 100 0 0\n3 100 100 0\n[ELEMENTS]\nNUMBER_OF_ELEMENTS = 100000\n{ node_1 node_2 node_3 mu }\n";
  for (int i = 0; i < 100000; ++i) text += "1 2 3 1.0\n";
  const auto f = write_text("stack.rdf", text);
  const SurfaceMesh mesh = load_rdf(f);
  ASSERT_EQ(mesh.triangles.size(), 100000u);
  expect_refused([&] { StaticSurface s(mesh); }, f, 0, "overlap too much to index");
}

// A header's counts alone asked for a 240 GB reservation (std::bad_alloc, exit 1).
TEST(ImportLimits, CrgHeaderAskingForHugeMemoryIsRefused) {
  std::string text = read_bytes(std::string(CABSIM_SAMPLE_DATA) + "/roads/handmade_curved_banked_sloped.crg");
  const std::string key = "REFERENCE_LINE_END_U     = 22.0";
  const auto at = text.find(key);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, key.size(), "REFERENCE_LINE_END_U     = 100000000.0");
  const auto f = write_text("huge.crg", text);
  expect_refused([&] { load_crg(f); }, f, 0, "more than the limit of 268435456");
}

// A PNG of a few dozen bytes whose header claims 65537 x 65537 pixels (4.2 GB of rows; 69 bytes in the report).
TEST(ImportLimits, PngClaimingHugeSizeIsRefused) {
  const std::string ihdr = be32(65537) + be32(65537) + std::string("\x10\x00\x00\x00\x00", 5);  // 16-bit grey
  const std::string png = std::string("\x89PNG\r\n\x1a\n", 8) + png_chunk("IHDR", ihdr) + png_chunk("IDAT", "") +
                          png_chunk("IEND", "");
  const auto f = write_text("huge.png", png);
  expect_refused([&] { load_heightmap_png(f, {}); }, f, 0, "65537 x 65537 pixels, more than the limit of 16385");
  // Within the side limit, a claim its few bytes cannot hold is refused before the rows are made.
  const std::string ihdr2 = be32(16000) + be32(16000) + std::string("\x10\x00\x00\x00\x00", 5);
  const auto f2 = write_text("claims.png", std::string("\x89PNG\r\n\x1a\n", 8) + png_chunk("IHDR", ihdr2) +
                                               png_chunk("IDAT", "") + png_chunk("IEND", ""));
  expect_refused([&] { load_heightmap_png(f2, {}); }, f2, 0, "488.3 MiB of pixel rows, more than its 57 bytes can hold");
}

// libpng's warnings went to stderr, outside the error format: a damaged text chunk is skipped quietly.
TEST(ImportLimits, PngWarningsDoNotReachTheTerminal) {
  const auto good = temp_path("small.png");
  write_grey16_png(good, 3, 2, {0, 100, 200, 300, 400, 500});
  std::string png = read_bytes(good);
  std::string bad_text = png_chunk("tEXt", std::string("Comment\0x", 9));
  bad_text[bad_text.size() - 1] ^= 0x55;  // its CRC no longer matches
  png.insert(8 + 25, bad_text);           // after the signature and IHDR
  const auto f = write_text("warned.png", png);
  testing::internal::CaptureStderr();
  const Heightmap h = load_heightmap_png(f, {});
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(h.columns(), 3);
  EXPECT_EQ(err, "");
}

// Devices and FIFOs never end: every terrain reader refuses a file that is not regular.
TEST(ImportLimits, NonRegularFilesAreRefusedNotReadForever) {
  const std::filesystem::path zero = "/dev/zero";
  expect_refused([&] { load_heightmap_png(zero, {}); }, zero, 0, "not a regular file");
  expect_refused([&] { load_vrml(zero); }, zero, 0, "not a regular file");
  expect_refused([&] { load_rdf(zero); }, zero, 0, "not a regular file");
  expect_refused([&] { load_crg(zero); }, zero, 0, "not a regular file");
  const auto fifo = temp_path("terrain.fifo");
  std::filesystem::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expect_refused([&] { load_vrml(fifo); }, fifo, 0, "not a regular file");
  std::filesystem::remove(fifo);
}

// A damaged road named the line but not the column of its bad number.
TEST(ImportLimits, BadNumberInARoadNamesItsColumn) {
  const auto f = write_text("column.rdf",
                            "[UNITS]\nLENGTH = 'meter'\n[MODEL]\nMETHOD = '3D'\n[NODES]\nNUMBER_OF_NODES = 3\n"
                            "{ node x_value y_value z_value }\n1 0 0 0\n  2   10 0\x1b[31m 0\n3 10 10 0\n");
  try {
    load_rdf(f);
    ADD_FAILURE() << "accepted";
  } catch (const cabsim::InputError& e) {
    EXPECT_EQ(e.line(), 9) << e.what();
    EXPECT_EQ(e.column(), 10) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad number \"0\\x1b[31m\""), std::string::npos) << e.what();
  }
}

// Found by fuzz_png: a libpng error inside the rows' read jumped (longjmp) past the destructor
// of the rows' vector, leaking it (ASan's leak check in scripts/fuzz.sh's sanitized tests).
TEST(ImportLimits, TruncatedPngIsRefusedAndLeaksNothing) {
  const auto good = temp_path("whole.png");
  std::vector<std::uint16_t> grey(64 * 64);
  for (std::size_t i = 0; i < grey.size(); ++i) grey[i] = static_cast<std::uint16_t>(i * 977);
  write_grey16_png(good, 64, 64, grey);
  const std::string png = read_bytes(good);
  const auto f = write_text("cut.png", png.substr(0, png.size() / 2));
  expect_refused([&] { load_heightmap_png(f, {}); }, f, 0, "corrupt PNG");
  expect_refused([&] { load_rgb_png(f); }, f, 0, "corrupt PNG");
}
