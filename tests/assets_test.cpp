// Where the shipped assets are found at run time (engine/assets.h): beside the engine's binary, or $VANTAGE_ASSETS;
// never the source path of the machine that built it (tests/install_test.sh checks a moved install).
#include "engine/assets.h"
#include "engine/error.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

namespace vantage {
namespace {

// Restores $VANTAGE_ASSETS as it was when the test ends.
class AssetsVariable {
 public:
  AssetsVariable() {
    if (const char* value = std::getenv("VANTAGE_ASSETS")) saved_ = value;
  }
  ~AssetsVariable() {
    if (saved_) ::setenv("VANTAGE_ASSETS", saved_->c_str(), 1);
    else ::unsetenv("VANTAGE_ASSETS");
  }

 private:
  std::optional<std::string> saved_;
};

TEST(Assets, TheBuildTreeFindsTheSourceAssetsThroughTheLinkBesideTheLibrary) {
  AssetsVariable keep;
  ::unsetenv("VANTAGE_ASSETS");
  const std::filesystem::path found = asset_path("scenes/search_room.yaml");
  const std::filesystem::path source = std::filesystem::path(VANTAGE_SOURCE_DIR) / "assets/scenes/search_room.yaml";
  EXPECT_TRUE(std::filesystem::equivalent(found, source)) << found;
  // Found beside the binary, not by the source path compiled into it (in an in-source build the two coincide).
  if (!std::filesystem::equivalent(std::filesystem::canonical("/proc/self/exe").parent_path(), VANTAGE_SOURCE_DIR)) {
    EXPECT_EQ(found.string().find(std::string(VANTAGE_SOURCE_DIR) + "/assets/"), std::string::npos) << found;
  }
}

TEST(Assets, TheVariableChoosesTheDirectoryAndMustNameOne) {
  AssetsVariable keep;
  const std::filesystem::path elsewhere = std::filesystem::temp_directory_path();
  ::setenv("VANTAGE_ASSETS", elsewhere.c_str(), 1);
  EXPECT_EQ(assets_directory(), elsewhere);
  EXPECT_EQ(asset_path("cameras/default.yaml"), elsewhere / "cameras/default.yaml");
  ::setenv("VANTAGE_ASSETS", "/nonexistent/assets", 1);
  try {
    assets_directory();
    FAIL() << "a missing directory was taken";
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "VANTAGE_ASSETS");
    EXPECT_EQ(error.value(), "/nonexistent/assets");
  }
}

}  // namespace
}  // namespace vantage
