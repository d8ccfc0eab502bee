// The headless-Chromium driver against a page of its own (a data: URL, no network): input
// arrives with the right coordinates, keys and signs, screenshots show the page, and failures
// (a JavaScript exception, a bad navigation, Chromium killed) throw with what happened.
#include "browser.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <stb_image.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace {

using felis::testing::Browser;

// A 200×100 button at the top left (blue; red with the page after a click), a text input, and
// listeners that record what arrives.
constexpr const char* kPage = R"(<!doctype html>
<html><head><style>
  html, body { margin: 0; padding: 0; }
  body { background: #fff; }  /* the canvas takes the body's colour */
  #button { position: absolute; left: 0; top: 0; width: 200px; height: 100px; margin: 0;
            border: 0; padding: 0; background: #00f; }
  #text { position: absolute; left: 0; top: 150px; width: 300px; height: 30px; }
</style></head><body>
<button id="button"></button>
<input id="text">
<script>
  window.clicks = []; window.keys = []; window.wheels = []; window.moves = [];
  const button = document.getElementById('button');
  button.addEventListener('click', e => {
    document.body.style.background = 'red';
    button.style.background = 'red';
    clicks.push({x: e.clientX, y: e.clientY, button: e.button, detail: e.detail});
  });
  document.addEventListener('keydown', e => keys.push(
      {key: e.key, code: e.code, keyCode: e.keyCode, ctrl: e.ctrlKey, shift: e.shiftKey,
       alt: e.altKey, meta: e.metaKey}));
  document.addEventListener('wheel', e => wheels.push(
      {dx: e.deltaX, dy: e.deltaY, x: e.clientX, y: e.clientY}), {passive: true});
  document.addEventListener('pointermove', e => moves.push(
      {x: e.clientX, y: e.clientY, buttons: e.buttons}));
  console.log('page ready', 42);
</script></body></html>)";

std::string percent_encoded(const std::string& text) {
  std::string out;
  for (const unsigned char c : text) {
    if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9')) {
      out.push_back(static_cast<char>(c));
    } else {
      std::array<char, 4> hex{};
      std::snprintf(hex.data(), hex.size(), "%%%02X", c);
      out += hex.data();
    }
  }
  return out;
}

std::string page_url() {
  std::string url = "data:text/html;charset=utf-8,";
  url += percent_encoded(kPage);
  return url;
}

struct Rgba {
  int r, g, b, a;
};

// The pixel at (x, y) of a PNG, top row first.
Rgba pixel(const std::vector<std::uint8_t>& png, int x, int y, int* width = nullptr,
           int* height = nullptr) {
  int w = 0, h = 0, channels = 0;
  std::unique_ptr<stbi_uc, void (*)(void*)> image(
      stbi_load_from_memory(png.data(), static_cast<int>(png.size()), &w, &h, &channels, 4),
      stbi_image_free);
  if (!image) throw std::runtime_error(std::string("not a PNG: ") + stbi_failure_reason());
  if (width) *width = w;
  if (height) *height = h;
  const stbi_uc* p = image.get() + (static_cast<std::size_t>(y) * w + x) * 4;
  return {p[0], p[1], p[2], p[3]};
}

bool is_red(const Rgba& c) {
  return c.r > 240 && c.g < 15 && c.b < 15;
}
bool is_blue(const Rgba& c) {
  return c.r < 15 && c.g < 15 && c.b > 240;
}
bool is_white(const Rgba& c) {
  return c.r > 240 && c.g > 240 && c.b > 240;
}

TEST(Base64, DecodesPaddedUnpaddedAndAllSixtyFourDigits) {
  using felis::testing::base64_decode;
  const auto text = [](const std::vector<std::uint8_t>& bytes) {
    return std::string(bytes.begin(), bytes.end());
  };
  EXPECT_EQ(text(base64_decode("TWFu")), "Man");
  EXPECT_EQ(text(base64_decode("TWE=")), "Ma");
  EXPECT_EQ(text(base64_decode("TQ==")), "M");
  EXPECT_EQ(text(base64_decode("TWE")), "Ma");
  EXPECT_EQ(text(base64_decode("")), "");
  // Every digit: bytes 0x00 0x10 0x83 ... 0xf3 0xdf 0xbf come from "ABCD...+/".
  const auto all =
      base64_decode("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/");
  ASSERT_EQ(all.size(), 48u);
  EXPECT_EQ(all[0], 0x00);
  EXPECT_EQ(all[1], 0x10);
  EXPECT_EQ(all[2], 0x83);
  EXPECT_EQ(all[45], 0xf3);
  EXPECT_EQ(all[46], 0xdf);
  EXPECT_EQ(all[47], 0xbf);
  EXPECT_THROW(base64_decode("TW*u"), std::runtime_error);
}

TEST(Browser, FindsChromium) {
  const auto chromium = Browser::find_chromium();
  ASSERT_TRUE(chromium.has_value()) << "ctest sets FELIS_CHROMIUM to the configured Chromium";
}

// FELIS_CHROMIUM set to something else for one scope.
class ChosenChromium {
 public:
  explicit ChosenChromium(const char* path) {
    if (const char* old = std::getenv("FELIS_CHROMIUM")) saved_ = old;
    setenv("FELIS_CHROMIUM", path, 1);
  }
  ~ChosenChromium() {
    if (saved_)
      setenv("FELIS_CHROMIUM", saved_->c_str(), 1);
    else
      unsetenv("FELIS_CHROMIUM");
  }

 private:
  std::optional<std::string> saved_;
};

std::string start_error() {
  try {
    Browser browser({.timeout_seconds = 10});
  } catch (const std::runtime_error& error) {
    return error.what();
  }
  return "(started)";
}

TEST(Browser, AChromiumThatIsMissingOrFailsIsNamed) {
  {
    const ChosenChromium chosen("/nonexistent/chromium");
    EXPECT_FALSE(Browser::find_chromium().has_value());
    const auto text = start_error();
    EXPECT_NE(text.find("FELIS_CHROMIUM=/nonexistent/chromium is not an executable"),
              std::string::npos)
        << text;
  }
  {
    const ChosenChromium chosen("/tmp");  // a directory is not a program
    EXPECT_FALSE(Browser::find_chromium().has_value());
  }
  {
    const ChosenChromium chosen("false");  // on PATH, exits 1 at once
    ASSERT_TRUE(Browser::find_chromium().has_value());
    const auto text = start_error();
    // Its end is seen writing the first command or waiting for the reply, whichever comes first.
    EXPECT_NE(text.find("Chromium exited with status 1 while waiting for "), std::string::npos)
        << text;
    EXPECT_NE(text.find("Target.setDiscoverTargets"), std::string::npos) << text;
  }
}

TEST(Browser, ClickTypeKeysAndWheelArriveAsTheyWereSent) {
  Browser browser;
  browser.navigate(page_url());
  EXPECT_EQ(browser.evaluate("innerWidth"), 1280);
  EXPECT_EQ(browser.evaluate("innerHeight"), 800);

  browser.click(50, 40);
  const auto clicks = browser.evaluate("clicks");
  ASSERT_EQ(clicks.size(), 1u) << clicks.dump();
  EXPECT_EQ(clicks[0]["x"], 50);
  EXPECT_EQ(clicks[0]["y"], 40);
  EXPECT_EQ(clicks[0]["button"], 0);
  EXPECT_EQ(clicks[0]["detail"], 1);
  EXPECT_EQ(browser.evaluate("getComputedStyle(document.body).backgroundColor"), "rgb(255, 0, 0)");

  browser.click(100, 165);  // into the text input
  browser.insert_text("knot 3 → 0.25");
  EXPECT_EQ(browser.evaluate("document.getElementById('text').value"), "knot 3 → 0.25");

  browser.key("z", "KeyZ", 90, 2);               // Ctrl+Z
  browser.key("ArrowLeft", "ArrowLeft", 37, 8);  // Shift+Left
  const auto keys = browser.evaluate("keys");
  ASSERT_EQ(keys.size(), 2u) << keys.dump();
  EXPECT_EQ(keys[0]["key"], "z");
  EXPECT_EQ(keys[0]["code"], "KeyZ");
  EXPECT_EQ(keys[0]["keyCode"], 90);
  EXPECT_EQ(keys[0]["ctrl"], true);
  EXPECT_EQ(keys[0]["shift"], false);
  EXPECT_EQ(keys[0]["alt"], false);
  EXPECT_EQ(keys[1]["key"], "ArrowLeft");
  EXPECT_EQ(keys[1]["ctrl"], false);
  EXPECT_EQ(keys[1]["shift"], true);

  browser.wheel(600, 400, 0, 120);
  browser.wheel(600, 400, 0, -60);
  browser.wait_for("wheels.length == 2", 10);
  const auto wheels = browser.evaluate("wheels");
  EXPECT_GT(wheels[0]["dy"].get<double>(), 0) << wheels.dump();
  EXPECT_LT(wheels[1]["dy"].get<double>(), 0) << wheels.dump();
  EXPECT_EQ(wheels[0]["x"], 600);
  EXPECT_EQ(wheels[0]["y"], 400);
}

TEST(Browser, DragReportsTheHeldButtonInMoves) {
  Browser browser;
  browser.navigate(page_url());
  browser.mouse_move(300, 300);
  browser.mouse_down(300, 300);
  browser.mouse_move(340, 320);
  browser.mouse_up(340, 320);
  browser.mouse_move(360, 330);
  const auto moves = browser.evaluate("moves");
  ASSERT_EQ(moves.size(), 3u) << moves.dump();
  EXPECT_EQ(moves[0]["buttons"], 0);
  EXPECT_EQ(moves[1]["buttons"], 1);  // left held
  EXPECT_EQ(moves[1]["x"], 340);
  EXPECT_EQ(moves[1]["y"], 320);
  EXPECT_EQ(moves[2]["buttons"], 0);
}

TEST(Browser, ScreenshotShowsThePageBeforeAndAfterAClick) {
  Browser browser;
  browser.navigate(page_url());
  const auto before = browser.screenshot_png();
  ASSERT_GE(before.size(), 8u);
  const std::vector<std::uint8_t> signature = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  EXPECT_TRUE(std::equal(signature.begin(), signature.end(), before.begin()));
  int width = 0, height = 0;
  EXPECT_TRUE(is_blue(pixel(before, 100, 50, &width, &height)));
  EXPECT_EQ(width, 1280);
  EXPECT_EQ(height, 800);
  EXPECT_TRUE(is_white(pixel(before, 100, 700)));  // below the button: top row first
  EXPECT_TRUE(is_white(pixel(before, 250, 50)));   // right of it

  browser.click(100, 50);
  const auto after = browser.screenshot_png();
  const auto at_button = pixel(after, 100, 50);
  EXPECT_TRUE(is_red(at_button)) << at_button.r << ' ' << at_button.g << ' ' << at_button.b;
  EXPECT_TRUE(is_red(pixel(after, 1000, 700)));
}

TEST(Browser, ViewportChangesAreSeenByThePage) {
  Browser browser({.width = 640, .height = 480});
  browser.navigate(page_url());
  EXPECT_EQ(browser.evaluate("innerWidth"), 640);
  EXPECT_EQ(browser.evaluate("innerHeight"), 480);
  browser.set_viewport(800, 600);
  EXPECT_EQ(browser.evaluate("innerWidth"), 800);
  EXPECT_EQ(browser.evaluate("innerHeight"), 600);
  int width = 0, height = 0;
  pixel(browser.screenshot_png(), 0, 0, &width, &height);
  EXPECT_EQ(width, 800);
  EXPECT_EQ(height, 600);
}

TEST(Browser, EvaluateReturnsValuesAwaitsPromisesAndWaits) {
  Browser browser;
  browser.navigate(page_url());
  EXPECT_EQ(browser.evaluate("({a: [1, 2], b: 'c'})"), nlohmann::json({{"a", {1, 2}}, {"b", "c"}}));
  EXPECT_EQ(browser.evaluate("new Promise(r => setTimeout(() => r(7), 50))"), 7);
  EXPECT_TRUE(browser.evaluate("undefined").is_null());
  browser.evaluate("setTimeout(() => { window.later = true; }, 100)");
  EXPECT_NO_THROW(browser.wait_for("window.later === true", 20));
  browser.evaluate("console.warn('knots', {a: 1, b: 'x'}, [1, 2])");
  browser.evaluate("setTimeout(() => { throw new Error('late failure'); }, 0)");
  browser.evaluate("new Promise(r => setTimeout(r, 100))");
  const auto messages = browser.console_messages();
  const auto seen = [&](const std::string& start) {
    return std::any_of(messages.begin(), messages.end(),
                       [&](const std::string& m) { return m.rfind(start, 0) == 0; });
  };
  const std::string all = nlohmann::json(messages).dump();
  EXPECT_TRUE(seen("console.log: page ready 42")) << all;
  EXPECT_TRUE(seen("console.warning: knots Object {a: 1, b: x} Array(2) [1, 2]")) << all;
  EXPECT_TRUE(seen("uncaught: Error: late failure")) << all;
}

TEST(Browser, FailuresThrowWithWhatHappened) {
  Browser browser;
  browser.navigate(page_url());
  const auto message_of = [&](auto&& action) -> std::string {
    try {
      action();
    } catch (const std::runtime_error& error) {
      return error.what();
    }
    return "(nothing thrown)";
  };
  {
    const auto text = message_of([&] { browser.evaluate("throw new Error('knot 4 is gone')"); });
    EXPECT_NE(text.find("knot 4 is gone"), std::string::npos) << text;
  }
  {
    const auto text = message_of([&] { browser.evaluate("undefinedFunction()"); });
    EXPECT_NE(text.find("ReferenceError"), std::string::npos) << text;
  }
  {
    const auto text = message_of([&] { browser.wait_for("window.never === 1", 0.2); });
    EXPECT_NE(text.find("window.never === 1"), std::string::npos) << text;
  }
  {
    const auto text = message_of([&] { browser.navigate("not a url at all"); });
    EXPECT_NE(text.find("Page.navigate failed"), std::string::npos) << text;
  }
  {
    const auto text =
        message_of([&] { browser.navigate("file:///nonexistent/felis-browser-test.html"); });
    EXPECT_NE(text.find("ERR_FILE_NOT_FOUND"), std::string::npos) << text;
  }
  // The page still answers after each of them.
  EXPECT_EQ(browser.evaluate("1 + 1"), 2);
}

TEST(Browser, ChromiumKilledThrowsNamingHowItEnded) {
  Browser browser;
  browser.navigate(page_url());
  ASSERT_EQ(kill(browser.pid(), SIGKILL), 0);
  try {
    browser.evaluate("1 + 1");
    FAIL() << "evaluate on a killed Chromium returned";
  } catch (const std::runtime_error& error) {
    const std::string text = error.what();
    EXPECT_NE(text.find("killed by signal 9"), std::string::npos) << text;
    EXPECT_NE(text.find("Runtime.evaluate"), std::string::npos) << text;
  }
  // Later calls say so at once, without waiting out a timeout.
  try {
    browser.screenshot_png();
    FAIL() << "a screenshot of a killed Chromium returned";
  } catch (const std::runtime_error& error) {
    const std::string text = error.what();
    EXPECT_NE(text.find("not running (it was killed by signal 9 earlier)"), std::string::npos)
        << text;
  }
}

}  // namespace
