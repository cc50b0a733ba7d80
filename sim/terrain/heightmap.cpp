#include "sim/terrain/heightmap.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include <png.h>

#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"
#include "sim/core/input_file.hpp"

namespace cabsim::terrain {

Heightmap::Heightmap(int columns, int rows, std::vector<float> heights_m, const HeightmapDef& def)
    : columns_(columns), rows_(rows), heights_(std::move(heights_m)), def_(def) {
  if (columns < 2 || rows < 2 || heights_.size() != static_cast<std::size_t>(columns) * rows)
    throw InputError("height map needs at least 2x2 samples and one height per sample");
  update_range();
  cache_cell();
}

void Heightmap::cache_cell() {
  int exponent = 0;
  cell_power_of_two_ = std::isfinite(def_.cell_m) && def_.cell_m > 0.0 && std::frexp(def_.cell_m, &exponent) == 0.5;
  inverse_cell_ = cell_power_of_two_ ? 1.0 / def_.cell_m : 0.0;
}

void Heightmap::update_range() {
  const auto [lo, hi] = std::minmax_element(heights_.begin(), heights_.end());
  min_ = *lo;
  max_ = *hi;
}

bool Heightmap::contains(double x, double y) const {
  const double u = (x - def_.origin_x_m) / def_.cell_m;
  const double v = (y - def_.origin_y_m) / def_.cell_m;
  return u >= 0.0 && v >= 0.0 && u <= columns_ - 1 && v <= rows_ - 1;
}

void Heightmap::normal(double x, double y, double n[3]) const {
  const CellPoint c = locate(x, y);
  const double h00 = at(c.i, c.j), h10 = at(c.i + 1, c.j), h01 = at(c.i, c.j + 1), h11 = at(c.i + 1, c.j + 1);
  double dzdx, dzdy;
  if (c.fu >= c.fv) {
    dzdx = (h10 - h00) / def_.cell_m;
    dzdy = (h11 - h10) / def_.cell_m;
  } else {
    dzdx = (h11 - h01) / def_.cell_m;
    dzdy = (h01 - h00) / def_.cell_m;
  }
  const double len = std::sqrt(dzdx * dzdx + dzdy * dzdy + 1.0);
  n[0] = -dzdx / len;
  n[1] = -dzdy / len;
  n[2] = 1.0 / len;
}

namespace {
struct PngReader {
  FILE* file = nullptr;
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~PngReader() {
    if (png) png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
    if (file) std::fclose(file);
  }
};

[[noreturn]] void png_fail(const std::filesystem::path& file, const std::string& what) {
  throw InputError(file.string(), 0, 0, what);
}

void on_png_error(png_structp png, png_const_charp message) {
  auto* text = static_cast<std::string*>(png_get_error_ptr(png));
  *text = message;
  png_longjmp(png, 1);
}

// libpng's warnings (an odd colour profile, a damaged ancillary chunk) do not stop the read and
// must not reach the user's terminal as lines outside the error format.
void on_png_warning(png_structp, png_const_charp) {}

// A side of 16385 pixels (2^14 + 1, a ROAM size) is far past any shipped map and bounds the
// rows a header can ask for: a 69-byte file may claim 65537 x 65537 pixels (4.2 GB).
constexpr png_uint_32 kMaxPngSide = 16385;

// Reads the whole image into rows after the caller's transforms. Returns bit depth and channels.
struct Decoded {
  int width = 0, height = 0, channels = 0, bit_depth = 0;
  std::vector<std::uint8_t> data;  // rows top first, tightly packed
};

Decoded decode(const std::filesystem::path& path, bool to_rgb8) {
  PngReader r;
  std::string error;
  check_input_file(path, 512 * kMiB, "PNG file");
  r.file = std::fopen(path.c_str(), "rb");
  if (!r.file) png_fail(path, "cannot open file (missing or unreadable)");
  unsigned char signature[8];
  if (std::fread(signature, 1, 8, r.file) != 8 || png_sig_cmp(signature, 0, 8) != 0)
    png_fail(path, "not a PNG file");
  r.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &error, on_png_error, on_png_warning);
  r.info = png_create_info_struct(r.png);
  // Every object a libpng error's longjmp passes must live before setjmp: the jump back skips
  // the destructors of anything made after it (the fuzzer found the rows' vector leaking).
  Decoded d;
  std::vector<png_bytep> rows;
  if (setjmp(png_jmpbuf(r.png))) png_fail(path, "corrupt PNG: " + printable(error, 200));
  png_init_io(r.png, r.file);
  png_set_sig_bytes(r.png, 8);
  png_read_info(r.png, r.info);
  const png_uint_32 width = png_get_image_width(r.png, r.info), height = png_get_image_height(r.png, r.info);
  if (width > kMaxPngSide || height > kMaxPngSide)
    png_fail(path, "image is " + std::to_string(width) + " x " + std::to_string(height) +
                       " pixels, more than the limit of " + std::to_string(kMaxPngSide) + " on a side");
  // Deflate packs at most 1032 bytes into one, so a file's size bounds the rows it can really
  // hold: a header claiming more is refused before the rows are allocated.
  const double claimed = (static_cast<double>(png_get_rowbytes(r.png, r.info)) + 1.0) * height;
  const double holdable = 1032.0 * static_cast<double>(std::filesystem::file_size(path)) + 65536.0;
  if (claimed > holdable)
    png_fail(path, "image claims " + byte_size_text(claimed) + " of pixel rows, more than its " +
                       byte_size_text(static_cast<double>(std::filesystem::file_size(path))) + " can hold (truncated?)");
  const int color = png_get_color_type(r.png, r.info);
  int depth = png_get_bit_depth(r.png, r.info);
  if (to_rgb8) {
    if (depth == 16) png_set_strip_16(r.png);
    if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(r.png);
    if (color == PNG_COLOR_TYPE_GRAY || color == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(r.png);
    if (depth < 8) png_set_packing(r.png);
    png_set_strip_alpha(r.png);
  } else {
    if (color != PNG_COLOR_TYPE_GRAY) png_fail(path, "a height map must be a greyscale PNG (8 or 16 bit)");
    if (depth < 8) png_set_expand_gray_1_2_4_to_8(r.png);
    if (depth == 16) png_set_swap(r.png);  // to host order (little-endian) for uint16 reads
  }
  png_read_update_info(r.png, r.info);
  d.width = static_cast<int>(png_get_image_width(r.png, r.info));
  d.height = static_cast<int>(png_get_image_height(r.png, r.info));
  d.channels = png_get_channels(r.png, r.info);
  d.bit_depth = png_get_bit_depth(r.png, r.info);
  const std::size_t row_bytes = png_get_rowbytes(r.png, r.info);
  d.data.resize(row_bytes * d.height);
  rows.assign(static_cast<std::size_t>(d.height), nullptr);
  for (int y = 0; y < d.height; ++y) rows[y] = d.data.data() + row_bytes * y;
  png_read_image(r.png, rows.data());
  return d;
}

struct PngWriter {
  FILE* file = nullptr;
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~PngWriter() {
    if (png) png_destroy_write_struct(&png, info ? &info : nullptr);
    if (file) std::fclose(file);
  }
};

void write_png(const std::filesystem::path& path, int width, int height, int color, int depth,
               const std::uint8_t* data, std::size_t row_bytes, bool swap16) {
  PngWriter w;
  std::string error;
  w.file = std::fopen(path.c_str(), "wb");
  if (!w.file) throw RuntimeFailure("cannot write " + path.string());
  w.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, on_png_error, nullptr);
  w.info = png_create_info_struct(w.png);
  if (setjmp(png_jmpbuf(w.png))) throw RuntimeFailure("writing " + path.string() + ": " + error);
  png_init_io(w.png, w.file);
  png_set_IHDR(w.png, w.info, width, height, depth, color, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(w.png, w.info);
  if (swap16) png_set_swap(w.png);
  for (int y = 0; y < height; ++y) png_write_row(w.png, const_cast<png_bytep>(data + row_bytes * y));
  png_write_end(w.png, nullptr);
}
}  // namespace

Heightmap load_heightmap_png(const std::filesystem::path& file, const HeightmapDef& def) {
  const Decoded d = decode(file, false);
  if (d.width < 2 || d.height < 2) png_fail(file, "height map must be at least 2x2 pixels");
  std::vector<float> heights(static_cast<std::size_t>(d.width) * d.height);
  const double full = d.bit_depth == 16 ? 65535.0 : 255.0;
  for (int row = 0; row < d.height; ++row) {
    const int image_row = d.height - 1 - row;  // image top = north = last grid row
    for (int col = 0; col < d.width; ++col) {
      double grey;
      if (d.bit_depth == 16) {
        std::uint16_t v;
        std::memcpy(&v, d.data.data() + (static_cast<std::size_t>(image_row) * d.width + col) * 2, 2);
        grey = v;
      } else {
        grey = d.data[static_cast<std::size_t>(image_row) * d.width + col];
      }
      heights[static_cast<std::size_t>(row) * d.width + col] =
          static_cast<float>(def.height_offset_m + grey / full * def.height_scale_m);
    }
  }
  return Heightmap(d.width, d.height, std::move(heights), def);
}

RgbImage load_rgb_png(const std::filesystem::path& file) {
  Decoded d = decode(file, true);
  return RgbImage{d.width, d.height, std::move(d.data)};
}

void write_grey16_png(const std::filesystem::path& file, int width, int height, const std::vector<std::uint16_t>& grey) {
  write_png(file, width, height, PNG_COLOR_TYPE_GRAY, 16, reinterpret_cast<const std::uint8_t*>(grey.data()),
            static_cast<std::size_t>(width) * 2, true);
}

void write_rgb_png(const std::filesystem::path& file, const RgbImage& image) {
  write_png(file, image.width, image.height, PNG_COLOR_TYPE_RGB, 8, image.rgb.data(),
            static_cast<std::size_t>(image.width) * 3, false);
}

}  // namespace cabsim::terrain
