// Rewriting one table of a user's TOML file (a site calibration's [display] or [actuator]) and
// keeping the rest of it as the user wrote it: every other key, its comments, blank lines and line
// ends. The table is found by parsing the file, never by matching lines, so a multi-line string
// or array holding a line that looks like a header is only text.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "kobito/config/error.hpp"

namespace kobito {

// `text` (the TOML file `file`, named in errors) with its top-level table `name` replaced by
// `table`: TOML text that starts with the `[name]` header. Everything that defines `name` goes:
// its [name] table and its subtables ([name.sub], [[name.list]]) with the lines up to the next
// other table (except the comment lines right above that table's header, which are its own),
// and at the root the key/value lines `name.key = …` and `name = {…}`. `table` takes the place of
// the first [name] header with the comment lines above it kept, or goes at the end of the file
// after a blank line when there was none. `table` is written with the file's line ends (CRLF
// when its first line ends so). Errors: `text` not valid TOML (file:line:column), or the result
// not valid TOML (a `table` that is not TOML, or one that redefines a table kept in the file).
Result<std::string> ReplaceTomlTable(std::string_view text, const std::filesystem::path& file,
                                     std::string_view name, std::string_view table);

}  // namespace kobito
