#include "motion/png_plot.hpp"

#include <cairo.h>
#include <librsvg/rsvg.h>

#include <memory>

#include "sim/core/error.hpp"

namespace cabsim::motion {

namespace {

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
using Surface = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;

// The SVG document rendered at its own size (one pixel per unit) onto an opaque image surface.
Surface render(const std::string& svg, double width, double height) {
  GError* error = nullptr;
  RsvgHandle* handle = rsvg_handle_new_from_data(reinterpret_cast<const guint8*>(svg.data()), svg.size(), &error);
  if (!handle) {
    const std::string what = error ? error->message : "unknown error";
    if (error) g_error_free(error);
    throw RuntimeFailure("plot: librsvg refused the SVG: " + what);
  }
  Surface surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, static_cast<int>(width), static_cast<int>(height)));
  cairo_t* cr = cairo_create(surface.get());
  const RsvgRectangle viewport{0.0, 0.0, width, height};
  const gboolean ok = rsvg_handle_render_document(handle, cr, &viewport, &error);
  cairo_destroy(cr);
  g_object_unref(handle);
  if (!ok) {
    const std::string what = error ? error->message : "unknown error";
    if (error) g_error_free(error);
    throw RuntimeFailure("plot: librsvg could not render the SVG: " + what);
  }
  cairo_surface_flush(surface.get());
  return surface;
}

Surface render_plot(const std::string& title, const std::vector<double>& t, const std::vector<PlotPanel>& panels) {
  return render(svg_plot(title, t, panels), PlotLayout::width, PlotLayout::height(panels.size()));
}

}  // namespace

RgbImage raster_plot(const std::string& title, const std::vector<double>& t, const std::vector<PlotPanel>& panels) {
  const Surface s = render_plot(title, t, panels);
  RgbImage img{cairo_image_surface_get_width(s.get()), cairo_image_surface_get_height(s.get()), {}};
  img.rgb.resize(3 * static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height));
  const unsigned char* data = cairo_image_surface_get_data(s.get());
  const int stride = cairo_image_surface_get_stride(s.get());
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      // CAIRO_FORMAT_RGB24: one native-endian 32-bit word a pixel, 0x00RRGGBB.
      const auto px = *reinterpret_cast<const std::uint32_t*>(data + y * stride + 4 * x);
      std::uint8_t* out = &img.rgb[3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) + static_cast<std::size_t>(x))];
      out[0] = static_cast<std::uint8_t>(px >> 16);
      out[1] = static_cast<std::uint8_t>(px >> 8);
      out[2] = static_cast<std::uint8_t>(px);
    }
  return img;
}

void write_png_plot(const std::filesystem::path& path, const std::string& title, const std::vector<double>& t,
                    const std::vector<PlotPanel>& panels) {
  const Surface s = render_plot(title, t, panels);
  const cairo_status_t status = cairo_surface_write_to_png(s.get(), path.string().c_str());
  if (status != CAIRO_STATUS_SUCCESS)
    throw RuntimeFailure("writing " + path.string() + " failed: " + cairo_status_to_string(status));
}

}  // namespace cabsim::motion
