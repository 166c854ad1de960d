// The headless context: on this machine Mesa's llvmpipe through EGL; skipped where no EGL display can be made.
#include "engine/backends/egl_context.h"
#include "engine/backends/gl_objects.h"
#include "engine/evaluator.h"

#include "tests/backend_test_support.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>

namespace vantage {
namespace {

std::unique_ptr<EglContext> try_context(std::string& why) {
  try {
    return std::make_unique<EglContext>();
  } catch (const BackendUnavailable& unavailable) {
    why = unavailable.what();
    return nullptr;
  }
}

TEST(EglContext, GivesAnOpenGl45CoreContextThatNamesItsRenderer) {
  std::string why;
  auto context = try_context(why);
  if (!context) VANTAGE_SKIP_UNAVAILABLE() << why;
  context->make_current();
  GLint major = 0, minor = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  EXPECT_GE(major * 10 + minor, 45);
  EXPECT_FALSE(context->renderer().empty());
  EXPECT_NE(context->summary().find(context->renderer()), std::string::npos);
  // Objects are created and owned: a fresh buffer has a name and takes storage.
  GlBuffer buffer = create_buffer();
  ASSERT_TRUE(buffer);
  glNamedBufferStorage(buffer.id(), 64, nullptr, GL_DYNAMIC_STORAGE_BIT);
  EXPECT_NO_THROW(check_gl("buffer storage"));
  GlBuffer moved = std::move(buffer);
  EXPECT_FALSE(buffer);
  EXPECT_TRUE(moved);
}

// A GL error ends the call with the error's name and what was being done (the backends' check_gl calls), and the
// context asks to be told of a GPU reset (GL_LOSE_CONTEXT_ON_RESET), so a lost context is reported the same way.
TEST(EglContext, AGlErrorIsReportedByNameAndAResetWouldBeToo) {
  std::string why;
  auto context = try_context(why);
  if (!context) VANTAGE_SKIP_UNAVAILABLE() << why;
  context->make_current();
  EXPECT_NO_THROW(check_gl("a fresh context"));
  glBindBuffer(GL_ARRAY_BUFFER + 12345, 0);  // no such target: GL_INVALID_ENUM
  try {
    check_gl("binding a made-up target");
    FAIL() << "no error reported";
  } catch (const std::runtime_error& error) {
    EXPECT_EQ(std::string(error.what()), "OpenGL error GL_INVALID_ENUM in binding a made-up target");
  }
  EXPECT_NO_THROW(check_gl("after the error was read"));
  // Mesa takes the attribute (a driver that refuses it gets a plain context, so only Mesa's answer is known here).
  GLint strategy = 0;
  glGetIntegerv(GL_RESET_NOTIFICATION_STRATEGY, &strategy);
  if (context->is_software()) {
    EXPECT_EQ(strategy, GL_LOSE_CONTEXT_ON_RESET) << context->summary();
  }
  EXPECT_EQ(glGetGraphicsResetStatus(), GLenum(GL_NO_ERROR));
  EXPECT_EQ(gl_error_name(GL_CONTEXT_LOST), "GL_CONTEXT_LOST");
  EXPECT_EQ(gl_error_name(GL_OUT_OF_MEMORY), "GL_OUT_OF_MEMORY");
}

TEST(EglContext, ANonexistentDeviceIsUnavailableAndSaysWhatWasTried) {
  EglContextOptions options;
  options.device = 99;
  try {
    EglContext context(options);
    FAIL() << "a context on EGL device 99";
  } catch (const BackendUnavailable& unavailable) {
    EXPECT_NE(std::string(unavailable.what()).find("99"), std::string::npos) << unavailable.what();
  }
}

// The GL backends take the device from BackendOptions, not from the environment.
TEST(EglContext, TheGlBackendsUseTheDeviceTheirOptionsName) {
  const World world({0, 0, 0}, 1.0, {1, 1, 1});
  for (const char* name : {"egl", "egl-compute"}) {
    try {
      make_evaluator(name, world, {.egl_device = 99});
      FAIL() << name << " made on EGL device 99";
    } catch (const BackendUnavailable& unavailable) {
      EXPECT_NE(std::string(unavailable.what()).find("99"), std::string::npos) << unavailable.what();
    }
  }
}

}  // namespace
}  // namespace vantage
