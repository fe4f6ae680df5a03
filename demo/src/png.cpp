// PNG through libpng's simplified API (png_image_*), which reports errors in the struct instead of longjmp.
#include "ffd/demo/png.hpp"

#include "ffd/io/core/atomic_file.hpp"
#include "ffd/io/core/errors.hpp"

#include <png.h>

#include <cstring>

namespace ffd::demo {

void write_png(const std::string& path, const RgbImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(3) * image.width * image.height)
    throw kernel::InvalidArgument("write_png: image size and pixel buffer disagree");
  io::write_path_atomically(path, [&](const std::string& tmp) {
    png_image png;
    std::memset(&png, 0, sizeof png);
    png.version = PNG_IMAGE_VERSION;
    png.width = static_cast<png_uint_32>(image.width);
    png.height = static_cast<png_uint_32>(image.height);
    png.format = PNG_FORMAT_RGB;
    if (!png_image_write_to_file(&png, tmp.c_str(), 0, image.rgb.data(), 0, nullptr)) {
      const std::string why = png.message;
      png_image_free(&png);
      throw io::IoError(path, path + ": cannot write PNG: " + why);
    }
  });
}

RgbImage read_png(const std::string& path) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) throw io::IoError(path, path + ": cannot read PNG: " + png.message);
  png.format = PNG_FORMAT_RGB;
  RgbImage img;
  img.width = static_cast<int>(png.width);
  img.height = static_cast<int>(png.height);
  img.rgb.resize(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, img.rgb.data(), 0, nullptr)) {
    const std::string why = png.message;
    png_image_free(&png);
    throw io::ParseError(path, "malformed PNG: " + why);
  }
  return img;
}

}  // namespace ffd::demo
