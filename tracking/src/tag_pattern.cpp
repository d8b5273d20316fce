#include "kobito/tracking/tag_pattern.hpp"

#include <fmt/format.h>

#include "families.hpp"

namespace kobito::tracking {

Result<TagPattern> MakeTagPattern(std::string_view family_name, int id) {
  FamilyPtr family = CreateFamily(family_name);
  if (!family) return Fail("tag pattern", fmt::format("unknown tag family '{}'", family_name));
  if (id < 0 || id >= static_cast<int>(family->ncodes))
    return Fail(fmt::format("tag {}", id),
                fmt::format("{} has ids 0..{}", family_name, family->ncodes - 1));
  TagPattern p;
  const int n = family->total_width;
  p.total_cells = n;
  p.black_cells = family->width_at_border;
  p.white.assign(size_t(n) * n, 0);
  // The white ring just outside the black square (or, for reversed-border families, at it).
  const int white_width = family->width_at_border + (family->reversed_border ? 0 : 2);
  const int white_start = (n - white_width) / 2;
  for (int i = 0; i < white_width; ++i) {
    const int a = white_start + i, lo = white_start, hi = white_start + white_width - 1;
    p.white[size_t(lo) * n + a] = p.white[size_t(hi) * n + a] = 1;
    p.white[size_t(a) * n + lo] = p.white[size_t(a) * n + hi] = 1;
  }
  const int start = (n - family->width_at_border) / 2;
  const std::uint64_t code = family->codes[id];
  for (std::uint32_t i = 0; i < family->nbits; ++i)
    if (code & (std::uint64_t{1} << (family->nbits - i - 1)))
      p.white[size_t(int(family->bit_y[i]) + start) * n + int(family->bit_x[i]) + start] = 1;
  return p;
}

int FamilyIdCount(std::string_view family_name) {
  FamilyPtr family = CreateFamily(family_name);
  return family ? static_cast<int>(family->ncodes) : 0;
}

}  // namespace kobito::tracking
