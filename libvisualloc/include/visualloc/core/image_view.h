// A non-owning view of an 8-bit image, so that public headers need no OpenCV
// type. Rows are `stride_bytes` apart; pixels are `channels` bytes (1 = grey,
// 3 = BGR as OpenCV stores it). The caller keeps the memory alive.
#pragma once

#include <cstdint>

namespace visualloc {

struct ImageView {
  int width = 0;
  int height = 0;
  int channels = 1;
  int stride_bytes = 0;
  const std::uint8_t* data = nullptr;
};

}  // namespace visualloc
