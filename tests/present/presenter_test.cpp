// presenter — on the dummy video driver: a picture goes in and comes back, keys map to actions.
#include "cathlab/present/presenter.hpp"

#include <SDL.h>
#include <gtest/gtest.h>

#include <cstdlib>

namespace cathlab::present {
namespace {

class PresenterTest : public ::testing::Test {
 protected:
  void SetUp() override { setenv("SDL_VIDEODRIVER", "dummy", 1); }
};

void push_key(SDL_Keycode key, bool down, bool repeat = false) {
  SDL_Event e{};
  e.type = down ? SDL_KEYDOWN : SDL_KEYUP;
  e.key.keysym.sym = key;
  e.key.repeat = repeat ? 1 : 0;
  SDL_PushEvent(&e);
}

TEST_F(PresenterTest, ShowsAPictureAndReadsItBack) {
  Presenter p("cathlab test", 64, 48);
  EXPECT_EQ(p.driver(), "dummy");
  render::Image img;
  img.resize(64, 48);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      auto* q = img.pixel(x, y);
      q[0] = static_cast<std::uint8_t>(4 * x);
      q[1] = static_cast<std::uint8_t>(5 * y);
      q[2] = 77;
      q[3] = 255;
    }
  p.show(img);
  const render::Image back = p.read_back();
  ASSERT_EQ(back.width, 64);
  ASSERT_EQ(back.height, 48);
  EXPECT_EQ(back.pixel(10, 20)[0], 40);
  EXPECT_EQ(back.pixel(10, 20)[1], 100);
  EXPECT_EQ(back.pixel(10, 20)[2], 77);
}

TEST_F(PresenterTest, KeysBecomeActionsWithEdgesForHeldKeys) {
  Presenter p("cathlab test", 32, 32);
  p.poll();  // drain window events
  push_key(SDLK_SPACE, true);
  push_key(SDLK_SPACE, true, true);  // auto-repeat: ignored for a pedal
  push_key(SDLK_c, true);
  push_key(SDLK_SPACE, false);
  push_key(SDLK_r, true);
  push_key(SDLK_r, false);  // toggles report presses only
  push_key(SDLK_x, true);   // unmapped
  push_key(SDLK_ESCAPE, true);
  const auto ev = p.poll();
  ASSERT_EQ(ev.size(), 5u);
  EXPECT_EQ(ev[0].action, Action::kFluoroPedal);
  EXPECT_TRUE(ev[0].pressed);
  EXPECT_EQ(ev[1].action, Action::kContrast);
  EXPECT_EQ(ev[2].action, Action::kFluoroPedal);
  EXPECT_FALSE(ev[2].pressed);
  EXPECT_EQ(ev[3].action, Action::kToggleRoadmap);
  EXPECT_EQ(ev[4].action, Action::kQuit);
}

TEST(PresenterMap, NamesMapToActions) {
  Action a;
  ASSERT_TRUE(map_key("Left", a));
  EXPECT_EQ(a, Action::kRao);
  EXPECT_FALSE(map_key("F13", a));
}

}  // namespace
}  // namespace cathlab::present
