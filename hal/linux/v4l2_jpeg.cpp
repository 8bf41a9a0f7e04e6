// SPDX-License-Identifier: Apache-2.0
// MJPG decoding with libjpeg-turbo's libjpeg API straight into BGR (its
// JCS_EXT_BGR extension), so no colour conversion pass follows.
#include <csetjmp>
#include <cstdio>

#include <jpeglib.h>

#include "hal/linux/v4l2_camera.hpp"

namespace followd::hal::v4l2 {

namespace {

struct ErrorManager {
  jpeg_error_mgr base;
  std::jmp_buf jump;
};

[[noreturn]] void on_error(j_common_ptr info) {
  auto* mgr = reinterpret_cast<ErrorManager*>(info->err);
  std::longjmp(mgr->jump, 1);
}

void on_message(j_common_ptr) {}  // corrupt-data warnings: the frame still decodes; stay quiet

}  // namespace

bool decode_jpeg(const std::uint8_t* data, std::size_t size, cv::Mat& out) {
  if (data == nullptr || size < 4) return false;
  // Declared before setjmp: longjmp must not skip a destructor.
  cv::Mat image;
  jpeg_decompress_struct info{};
  ErrorManager err{};
  info.err = jpeg_std_error(&err.base);
  err.base.error_exit = on_error;
  err.base.output_message = on_message;
  if (setjmp(err.jump) != 0) {
    jpeg_destroy_decompress(&info);
    return false;
  }
  jpeg_create_decompress(&info);
  jpeg_mem_src(&info, data, static_cast<unsigned long>(size));
  if (jpeg_read_header(&info, TRUE) != JPEG_HEADER_OK) {
    jpeg_destroy_decompress(&info);
    return false;
  }
  info.out_color_space = JCS_EXT_BGR;
  jpeg_start_decompress(&info);
  image.create(static_cast<int>(info.output_height), static_cast<int>(info.output_width), CV_8UC3);
  while (info.output_scanline < info.output_height) {
    JSAMPROW row = image.ptr<JSAMPLE>(static_cast<int>(info.output_scanline));
    jpeg_read_scanlines(&info, &row, 1);
  }
  jpeg_finish_decompress(&info);
  jpeg_destroy_decompress(&info);
  out = image;
  return true;
}

}  // namespace followd::hal::v4l2
