// render/offscreen_context.h: both headless backends give an OpenGL 3.3 core context whose
// framebuffers read back what was drawn; a GL error is reported by name.
#include "render/offscreen_context.h"

#include <catch2/catch.hpp>

#include "render/render_target.h"
#include "render_fixtures.h"

namespace xmogen::render {
namespace {

void checkClearReadsBack(OffscreenContext& context) {
  const GlApi& gl = context.gl();
  RenderTarget target(gl, 37, 21);  // odd sizes: row padding and flipping must be right
  target.bind();
  gl.ClearColor(0.25f, 0.5f, 0.75f, 1);
  gl.Clear(GL_COLOR_BUFFER_BIT);
  // A scissored second clear marks the top-left corner, to catch an unflipped read.
  gl.Enable(GL_SCISSOR_TEST);
  gl.Scissor(0, 21 - 3, 5, 3);
  gl.ClearColor(1, 0, 0, 1);
  gl.Clear(GL_COLOR_BUFFER_BIT);
  gl.Disable(GL_SCISSOR_TEST);
  const RgbImage image = target.read();
  REQUIRE(image.width == 37);
  REQUIRE(image.height == 21);
  CHECK(test::channelDistance(image.at(20, 10), Rgb{64, 128, 191}) <= 1);
  CHECK(test::channelDistance(image.at(0, 0), Rgb{255, 0, 0}) == 0);
  CHECK(test::channelDistance(image.at(4, 2), Rgb{255, 0, 0}) == 0);
  CHECK(test::channelDistance(image.at(5, 2), Rgb{64, 128, 191}) <= 1);
  CHECK(test::channelDistance(image.at(0, 20), Rgb{64, 128, 191}) <= 1);
  CHECK(drainGlErrors(gl).empty());
}

TEST_CASE("the EGL device backend gives a 3.3 core context that reads back", "[render][context]") {
  auto context = OffscreenContext::create(GlBackend::kEglDevice);
  CHECK(context->backend() == GlBackend::kEglDevice);
  INFO(context->description());
  checkClearReadsBack(*context);
}

TEST_CASE("the OSMesa backend gives a 3.3 core context that reads back", "[render][context]") {
  auto context = OffscreenContext::create(GlBackend::kOsMesa);
  CHECK(context->backend() == GlBackend::kOsMesa);
  INFO(context->description());
  checkClearReadsBack(*context);
}

TEST_CASE("XMOGEN_GL_BACKEND picks the backend and a wrong value is refused", "[render][context]") {
  ::setenv("XMOGEN_GL_BACKEND", "osmesa", 1);
  auto context = OffscreenContext::create();
  CHECK(context->backend() == GlBackend::kOsMesa);
  ::setenv("XMOGEN_GL_BACKEND", "vulkan", 1);
  CHECK_THROWS_WITH(OffscreenContext::create(),
                    Catch::Contains("XMOGEN_GL_BACKEND") && Catch::Contains("vulkan"));
  ::unsetenv("XMOGEN_GL_BACKEND");
}

TEST_CASE("a GL error is reported with its name and where it happened", "[render][context]") {
  OffscreenContext& context = test::sharedContext();
  const GlApi& gl = context.gl();
  REQUIRE(drainGlErrors(gl).empty());
  gl.Enable(0x7fff);  // no such capability
  CHECK_THROWS_WITH(throwOnGlErrors(gl, "the test's bad call"),
                    Catch::Contains("GL_INVALID_ENUM") && Catch::Contains("the test's bad call"));
  CHECK_NOTHROW(throwOnGlErrors(gl, "nothing"));  // reading cleared them
}

TEST_CASE("a render target refuses an impossible size", "[render][context]") {
  OffscreenContext& context = test::sharedContext();
  CHECK_THROWS_WITH(RenderTarget(context.gl(), 0, 10), Catch::Contains("0x10"));
  CHECK_THROWS_AS(RenderTarget(context.gl(), 10, 9000), std::invalid_argument);
}

}  // namespace
}  // namespace xmogen::render
