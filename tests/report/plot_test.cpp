#include <gtest/gtest.h>

#include <cmath>

#include "flyloc/report/html.hpp"
#include "flyloc/report/plot.hpp"
#include "flyloc/report/svg.hpp"
#include "report_test_util.hpp"

namespace flyloc::report {
namespace {

TEST(Svg, NumbersAreFixedAndNeverNegativeZero) {
  EXPECT_EQ(num(1.25, 1), "1.2");  // round-half-even of the binary value: 1.25 is exact, fmt gives 1.2
  EXPECT_EQ(num(-0.04, 1), "0.0");
  EXPECT_EQ(num(-0.0, 2), "0.00");
  EXPECT_EQ(num(-0.06, 1), "-0.1");
  EXPECT_EQ(num(12.0, 0), "12");
  EXPECT_EQ(num(NAN), "0");
}

TEST(Svg, EscapesMarkup) { EXPECT_EQ(xml_escape("a<b & 'c' \"d\">"), "a&lt;b &amp; &#39;c&#39; &quot;d&quot;&gt;"); }

TEST(Svg, Base64MatchesRfc4648) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foob"), "Zm9vYg==");
  EXPECT_EQ(base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64(std::string("\xff\x00\x80", 3)), "/wCA");
}

TEST(Plot, NiceTicksByHand) {
  EXPECT_EQ(nice_ticks(0, 10, false), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(nice_ticks(-0.3, 0.9, false), (std::vector<double>{-0.25, 0, 0.25, 0.5, 0.75}));
  EXPECT_EQ(nice_ticks(0.15, 70, true), (std::vector<double>{0.2, 0.5, 1, 2, 5, 10, 20, 50}));
  EXPECT_EQ(nice_ticks(0.001, 50, true), (std::vector<double>{0.001, 0.01, 0.1, 1, 10}));
  EXPECT_TRUE(nice_ticks(1, 1, false).empty());
  EXPECT_TRUE(nice_ticks(0, 1, true).empty());  // log axis needs positive bounds
}

TEST(Plot, DrawsEverySeriesLegendAndWhiskersDeterministically) {
  std::vector<Series> s(2);
  s[0].name = "a";
  s[0].x = {1, 2, 3, 4};
  s[0].y = {1, NAN, 3, 4};  // NaN: no point, the line breaks
  s[0].y_low = {0.5, NAN, 2.5, 3.5};
  s[0].y_high = {1.5, NAN, 3.5, 4.5};
  s[1].name = "b <published>";
  s[1].x = {1, 4};
  s[1].y = {2, 2};
  s[1].marker = Marker::kStar;
  s[1].filled = false;
  s[1].line = false;
  PlotOptions o;
  o.title = "t";
  o.x.label = "x";
  o.y.label = "y";
  const std::string svg = plot_svg(o, s);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_EQ(test::count(svg, "class='point'"), 5u);
  EXPECT_EQ(test::count(svg, "class='whisker'"), 3u);
  EXPECT_EQ(test::count(svg, "class='legend'"), 1u);
  EXPECT_NE(svg.find("b &lt;published&gt;"), std::string::npos);
  EXPECT_NE(svg.find(" M"), std::string::npos) << "the NaN should start a new sub-path";
  EXPECT_EQ(svg, plot_svg(o, s));
}

TEST(Plot, LogAxisSkipsNonPositiveValues) {
  std::vector<Series> s(1);
  s[0].x = {0, 1, 2};
  s[0].y = {0, 10, 100};
  PlotOptions o;
  o.y.log = true;
  EXPECT_EQ(test::count(plot_svg(o, s), "class='point'"), 2u);
}

TEST(Plot, MarkersDifferPerSeries) {
  for (int k = 0; k + 1 < 7; ++k) {
    EXPECT_NE(series_look(k).marker, series_look(k + 1).marker);
    EXPECT_NE(series_look(k).color, series_look(k + 1).color);
  }
}

// A fixed plot against the committed SVG (FLYLOC_UPDATE_GOLDEN=1 rewrites it).
TEST(Plot, MatchesGolden) {
  std::vector<Series> s(2);
  s[0].name = "median";
  s[0].x = {0, 30, 45, 60, 90};
  s[0].y = {0.18, 0.22, 0.3, 0.5, 2.62};
  s[0].y_low = s[0].y;
  s[0].y_high = {0.41, 0.52, 0.69, 1.24, 6.48};
  s[1].name = "CRLB";
  s[1].x = s[0].x;
  s[1].y = {0.26, 0.31, 0.43, 0.73, 4.08};
  s[1].marker = Marker::kNone;
  s[1].dash = "6 4";
  s[1].color = "#000000";
  PlotOptions o;
  o.title = "Position error vs direction";
  o.x.label = "direction";
  o.x.suffix = "°";
  o.x.ticks = s[0].x;
  o.y.label = "error, m";
  o.y.log = true;
  test::expect_golden(plot_svg(o, s), "report_plot.svg");
}

}  // namespace
}  // namespace flyloc::report
