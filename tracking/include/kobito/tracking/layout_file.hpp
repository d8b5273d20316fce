// Tag layouts in and out of files other than by hand: the TOML text tracking reads
// (TagLayoutToml), and apriltag_ros's tag bundle description (ImportAprilTagRosBundle,
// `kobito tags import`, docs/tracking.md "Tag layouts from apriltag_ros").
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "kobito/config/error.hpp"
#include "kobito/tracking/tracking_config.hpp"

namespace kobito::tracking {

// `layout` as a TOML file that LoadTagLayout reads back to the same numbers (shortest round-trip
// decimals, quaternions with w >= 0). `header` (one or more lines, without '#') opens the file as a
// comment; notes[i], if given, follows tag i's [[tag]] as a comment.
std::string TagLayoutToml(const TagLayout& layout, std::string_view header,
                          std::span<const std::string> notes = {});

// One tag bundle of an apriltag_ros tags.yaml (standalone_tags and tag_bundles, each bundle's
// `layout: [{id, size, x, y, z, qw, qx, qy, qz}]` in the bundle frame) as a layout of `family`:
// the bundle named `bundle`, or the file's only one if `bundle` is empty. apriltag_ros's tag frame
// (x right, y up the printed tag, z out of it) is turned by 180 degrees about x into this
// project's (x right, y down, z into the surface); positions and sizes are the same. Named `name`,
// or the bundle's name if `name` is empty. Errors name the file, line and field.
Result<TagLayout> ImportAprilTagRosBundle(const std::filesystem::path& yaml,
                                          std::string_view bundle, std::string_view family,
                                          std::string_view name);

}  // namespace kobito::tracking
