// `kobito tags print`: printable sheets of the can's tags, the table's tags and the calibration
// boards (PDF, and PNG at a given resolution), with the layout or board file that matches what
// was printed (docs/calibration.md). `kobito tags import`: a layout file from another tool's
// description of the tags (apriltag_ros's tag bundles, docs/tracking.md).
#include <fmt/format.h>

#include <filesystem>
#include <fstream>

#include "commands.hpp"
#include "kobito/calibration/image_file.hpp"
#include "kobito/calibration/tag_sheet.hpp"
#include "kobito/config/board_def.hpp"
#include "kobito/config/data_dir.hpp"
#include "kobito/config/durable_file.hpp"
#include "kobito/config/world_def.hpp"
#include "kobito/runtime/output_rule.hpp"
#include "kobito/tracking/layout_file.hpp"

namespace kobito::runtime {
namespace {

namespace cal = kobito::calibration;

struct TagsArgs {
  std::string what;
  std::string out;
  double dpi = 300;
  std::string page = "a4";
  std::string layout;  // can, table: the layout file (default: the data folder's)
  std::string board;   // board, chessboard: board.toml (default: the data folder's)
  bool force = false;  // replace existing sheets in the folder
};

int RunTagsPrint(const TagsArgs& args) {
  auto fail = [](const std::string& what) {
    fmt::print(stderr, "kobito tags print: {}\n", what);
    return kExitBadInput;
  };
  const std::filesystem::path data = DefaultDataDir();
  auto page = cal::PageByName(args.page);
  if (!page) return fail(page.error().message());

  std::vector<cal::Sheet> sheets;
  std::filesystem::path source;  // the layout or board file that goes beside the sheets
  std::string name;              // file names: <name>.pdf, <name>[_<page>].png
  std::string summary;
  if (args.what == "can" || args.what == "table") {
    source = args.layout.empty() ? data / "tracking" / (args.what + "_tags.toml")
                                 : std::filesystem::path(args.layout);
    auto layout = tracking::LoadTagLayout(source);
    if (!layout) return fail(layout.error().message());
    double cut_m = 0;  // the can's faces are cut out at the cube's edge
    if (args.what == "can") {
      auto world = LoadWorldDef(data / "world.toml");
      if (!world) return fail(world.error().message());
      cut_m = world->can_size_m;
    }
    auto laid = cal::LayoutTagSheets(*layout, cut_m, *page);
    if (!laid) return fail(laid.error().message());
    sheets = std::move(*laid);
    name = args.what + "_tags";
    summary = fmt::format("{} tags of the {} layout", layout->tags.size(), layout->name);
  } else {
    source = args.board.empty() ? DefaultBoardFile() : std::filesystem::path(args.board);
    auto board = cal::LoadBoard(source);
    if (!board) return fail(board.error().message());
    const cal::BoardKind kind =
        args.what == "board" ? cal::BoardKind::kAprilGrid : cal::BoardKind::kChessboard;
    auto sheet = cal::LayoutBoardSheet(*board, kind, *page);
    if (!sheet) return fail(sheet.error().message());
    sheets.push_back(std::move(*sheet));
    name = std::string(cal::BoardName(kind));
    summary = cal::DescribeBoard(*board, kind);
  }

  auto png_name = [&](size_t i) {
    return sheets.size() == 1 ? name + ".png" : fmt::format("{}_{}.png", name, i + 1);
  };
  std::vector<std::string> outputs = {name + ".pdf", source.filename().string()};
  for (size_t i = 0; i < sheets.size(); ++i) outputs.push_back(png_name(i));
  if (auto ok = CheckOutputFolder("--out", args.out, outputs, args.force); !ok)
    return fail(ok.error().message());
  const std::filesystem::path dir = args.out;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return fail(fmt::format("{}: cannot create the folder: {}", args.out, ec.message()));
  std::vector<std::string> written;
  auto write = [&](const std::filesystem::path& file, const auto& bytes) {
    auto done = WriteFileAtomically(file, bytes, file.filename().string());
    if (done) written.push_back(file.filename().string());
    return done;
  };
  if (auto w = write(dir / (name + ".pdf"), cal::SheetsPdf(sheets, "Kobito " + name)); !w)
    return fail(w.error().message());
  for (size_t i = 0; i < sheets.size(); ++i) {
    auto png = cal::EncodePng(cal::RenderSheet(sheets[i], args.dpi), args.dpi);
    if (!png) return fail(png.error().message());
    auto w = write(dir / png_name(i), std::span<const std::uint8_t>(*png));
    if (!w) return fail(w.error().message());
  }
  // The data file the print was made from, byte for byte.
  std::ifstream in(source, std::ios::binary);
  const std::string text{std::istreambuf_iterator<char>(in), {}};
  if (auto w = write(dir / source.filename(), text); !w) return fail(w.error().message());

  fmt::print("{} on {} {} page{}; PNG at {:g} dpi\n", summary, sheets.size(), page->name,
             sheets.size() == 1 ? "" : "s", args.dpi);
  fmt::print("wrote {} in {}\n", fmt::join(written, ", "), args.out);
  fmt::print(
      "Print the PDF at 100% (actual size, no fit to page) and check the 100 mm bar with a "
      "ruler.\n");
  return kExitOk;
}

struct ImportArgs {
  std::string from;
  std::string file;
  std::string out;
  std::string bundle;
  std::string family = "tag36h11";
  std::string name;
  bool force = false;  // replace an existing --out
};

int RunTagsImport(const ImportArgs& args) {
  auto fail = [](const std::string& what) {
    fmt::print(stderr, "kobito tags import: {}\n", what);
    return kExitBadInput;
  };
  const OutputFile outputs[] = {{"--out", args.out}};
  if (auto ok = CheckOutputFiles(outputs, args.force); !ok) return fail(ok.error().message());
  auto layout = tracking::ImportAprilTagRosBundle(args.file, args.bundle, args.family, args.name);
  if (!layout) return fail(layout.error().message());
  const std::string header = fmt::format(
      "Tags of the {} layout, imported by `kobito tags import --from apriltag_ros` from\n{}.\n"
      "apriltag_ros's tag frame (x right, y up the printed tag, z out of it) turned by 180 deg\n"
      "about x into this project's: x right, y down the printed tag, z into the surface.",
      layout->name, args.file);
  if (auto w = WriteFileAtomically(args.out, tracking::TagLayoutToml(*layout, header),
                                   "the layout file");
      !w)
    return fail(w.error().message());
  std::vector<int> ids;
  for (const TagPlacement& t : layout->tags) ids.push_back(t.id);
  fmt::print("{} layout: {} tags of {} (ids {})\nwrote {}\n", layout->name, ids.size(),
             layout->family, fmt::join(ids, ", "), args.out);
  return kExitOk;
}

}  // namespace

void AddTagsCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<TagsArgs>();
  CLI::App* cmd =
      app.add_subcommand("tags", "printable AprilTag sheets; layouts from other tools' tag files");
  cmd->require_subcommand(1);
  CLI::App* print = cmd->add_subcommand(
      "print",
      "PDF and PNG sheets of the can's or table's tags or a calibration board, and the "
      "layout or board file that matches them");
  print->add_option("--what", args->what, "can | table | board (AprilGrid) | chessboard")
      ->required()
      ->check(CLI::IsMember({"can", "table", "board", "chessboard"}));
  print->add_option("--out", args->out, "folder to write the sheets into (created if missing)")
      ->required();
  print->add_option("--dpi", args->dpi, "resolution of the PNGs, dots per inch (default 300)")
      ->check(CLI::Range(50.0, 1200.0));
  print->add_option("--page", args->page, "page size: a4 (default), a3, letter")
      ->check(CLI::IsMember({"a4", "a3", "letter"}));
  print->add_option("--layout", args->layout,
                    "can, table: the layout file to print (default: the data folder's "
                    "tracking/<what>_tags.toml)");
  print->add_option("--board-file", args->board,
                    "board, chessboard: the board file (default: the data folder's "
                    "calibration/board.toml)");
  AddForceOption(*print, args->force);
  print->callback([args, &exit_code] { exit_code = RunTagsPrint(*args); });

  auto import_args = std::make_shared<ImportArgs>();
  CLI::App* import = cmd->add_subcommand(
      "import",
      "a layout file (tracking.toml's can_layout, table_layout) from another tool's tags");
  import->add_option("--from", import_args->from, "the other tool's format: apriltag_ros")
      ->required()
      ->check(CLI::IsMember({"apriltag_ros"}));
  import
      ->add_option("file", import_args->file,
                   "apriltag_ros: the tags.yaml with tag_bundles (config/tags.yaml)")
      ->required();
  import->add_option("--out", import_args->out, "the layout file to write (TOML)")->required();
  import->add_option("--bundle", import_args->bundle,
                     "the bundle to import (default: the file's only one)");
  import->add_option("--family", import_args->family,
                     "the tags' family (apriltag_ros keeps it in settings.yaml; default tag36h11)");
  import->add_option("--name", import_args->name, "the layout's name (default: the bundle's)");
  AddForceOption(*import, import_args->force);
  import->callback([import_args, &exit_code] { exit_code = RunTagsImport(*import_args);
});
}  // namespace kobito::runtime

}  // namespace kobito::runtime
