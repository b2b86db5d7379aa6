// render/offscreen_context.h: both headless backends give an OpenGL 3.3 core context whose
// framebuffers read back what was drawn; destroying a context leaves the one current on this
// thread bound; a thread's own context lasts the thread's life; a GL error is reported by name.
#include "render/offscreen_context.h"

#include <catch2/catch.hpp>

#include <thread>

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

TEST_CASE("destroying a context leaves the context current on this thread bound",
          "[render][context]") {
  for (GlBackend backend : {GlBackend::kEglDevice, GlBackend::kOsMesa}) {
    INFO(glBackendName(backend));
    auto kept = OffscreenContext::create(backend);
    auto other = OffscreenContext::create(backend);  // current now
    kept->makeCurrent();
    other.reset();  // must not unbind `kept` on the way out
    checkClearReadsBack(*kept);
  }
}

TEST_CASE("an EGL context made current again after an OSMesa one draws", "[render][context]") {
  auto egl = OffscreenContext::create(GlBackend::kEglDevice);
  OffscreenContext::create(GlBackend::kOsMesa).reset();  // took this thread's GL dispatch
  egl->makeCurrent();  // EGL still counts it as current: it must bind it afresh
  checkClearReadsBack(*egl);
}

TEST_CASE("a thread's own context is made once, kept, and leaves other threads' alone",
          "[render][context]") {
  OffscreenContext& main_context = test::sharedContext();
  const OffscreenContext *first = nullptr, *second = nullptr;
  Rgb cleared{};
  std::string error;
  std::thread worker([&] {
    try {
      first = &OffscreenContext::ofThisThread();
      second = &OffscreenContext::ofThisThread();
      const GlApi& gl = second->gl();
      RenderTarget target(gl, 8, 8);
      target.bind();
      gl.ClearColor(0, 1, 0, 1);
      gl.Clear(GL_COLOR_BUFFER_BIT);
      cleared = target.read().at(3, 3);
    } catch (const std::exception& e) {
      error = e.what();
    }
  });
  worker.join();  // its context is destroyed on the way out, on the worker
  REQUIRE(error.empty());
  CHECK(first == second);
  CHECK(first != &main_context);
  CHECK(test::channelDistance(cleared, Rgb{0, 255, 0}) == 0);
  // This thread's context is still current and draws, without being made current again.
  checkClearReadsBack(main_context);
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
