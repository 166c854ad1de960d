// Where the data Vantage ships is found at run time: the scenes, cameras, poses and planner defaults of assets/
// (the built-in search room the commands default to, among them).
//
// Looked up beside the binary that holds the engine (the shared library, or the program it is linked into), so
// that an installed tree can be moved and a build tree works without installing; never through the path of the
// machine that built it:
//   1. $VANTAGE_ASSETS, when set (it must name a directory);
//   2. <that binary's folder>/assets   (the build tree's link to the source's assets/);
//   3. share/vantage/assets of the prefix, as far from that folder as the install put it from lib/ (a shared
//      engine) or from bin/ (a program the engine is linked into statically).
// A program elsewhere that links a static engine (e.g. a consumer's build tree) sets VANTAGE_ASSETS.
#pragma once

#include <filesystem>

namespace vantage {

// The first of the places above that is a directory. Throws InputError for a $VANTAGE_ASSETS that is not a
// directory, and naming the places tried when none is.
std::filesystem::path assets_directory();

// assets_directory() / relative, e.g. asset_path("scenes/search_room.yaml").
std::filesystem::path asset_path(const std::filesystem::path& relative);

}  // namespace vantage
