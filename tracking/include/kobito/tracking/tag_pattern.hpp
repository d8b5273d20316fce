// The printed pattern of an AprilTag: which cells of the tag, white border included, are white.
// Printing (calibration/) and the synthetic scene draw tags from it.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "kobito/config/error.hpp"

namespace kobito::tracking {

struct TagPattern {
  int total_cells = 0;  // cells across the whole tag, white border included (10 for tag36h11)
  int black_cells = 0;  // cells across the black square whose edge is a layout's size_m (8)
  std::vector<std::uint8_t> white;  // total_cells^2, row after row from the top; 1 is white

  bool is_white(int col, int row) const { return white[size_t(row) * total_cells + col] != 0; }
};

// The pattern of tag `id` of `family` ("tag36h11", ...), as apriltag_to_image draws it.
Result<TagPattern> MakeTagPattern(std::string_view family, int id);

// How many ids `family` has (ids are 0..n-1); 0 for an unknown family.
int FamilyIdCount(std::string_view family);

}  // namespace kobito::tracking
