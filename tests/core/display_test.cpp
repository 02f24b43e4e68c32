#include <gtest/gtest.h>

#include <cmath>

#include "persuade/core/display.hpp"
#include "persuade/core/error.hpp"

using persuade::DisplayGeometry;
using persuade::InputError;

TEST(DisplayGeometry, PaperDefaultSpans31DegreesAnd30PxIsAbout075Degrees) {
  const auto g = DisplayGeometry::paper_default();
  // 2*atan(168.95/609.6) = 30.98 deg for a 337.9 mm wide panel at 24 in.
  EXPECT_NEAR(g.horizontal_fov_deg(), 30.98, 0.01);
  // 30 px at the centre: atan(30*0.26398/609.6) = 0.7443 deg.
  EXPECT_NEAR(g.angle_between_deg(640, 512, 670, 512), 0.7443, 1e-3);
}

TEST(DisplayGeometry, ConversionIsPerAxisAtanNotLinear) {
  const auto g = DisplayGeometry::paper_default();
  const auto edge = g.to_degrees(1280, 512);
  EXPECT_NEAR(edge.x, std::atan(168.95 / 609.6) * 180 / M_PI, 1e-9);
  EXPECT_NEAR(edge.y, 0.0, 1e-12);
  // A 100 px step near the edge subtends less than the same step at the centre.
  const double centre = g.angle_between_deg(640, 512, 740, 512);
  const double side = g.angle_between_deg(1180, 512, 1280, 512);
  EXPECT_LT(side, centre);
  double x = 0, y = 0;
  g.to_pixels(g.to_degrees(123.5, 987.25), x, y);
  EXPECT_NEAR(x, 123.5, 1e-9);
  EXPECT_NEAR(y, 987.25, 1e-9);
}

TEST(DisplayGeometry, ParsesSpecWithOptionalRefresh) {
  const auto g = DisplayGeometry::parse("1920x1080px,531.4x298.9mm,700mm,120hz");
  EXPECT_EQ(g.width_px, 1920);
  EXPECT_EQ(g.height_px, 1080);
  EXPECT_DOUBLE_EQ(g.width_mm, 531.4);
  EXPECT_DOUBLE_EQ(g.distance_mm, 700);
  EXPECT_DOUBLE_EQ(g.refresh_hz, 120);
  EXPECT_EQ(DisplayGeometry::parse(g.to_string()).to_string(), g.to_string());
}

TEST(DisplayGeometry, RejectsImpossibleGeometryWithTheOffendingPart) {
  try {
    DisplayGeometry::parse("1280x1024px,0x270.3mm,609.6mm");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "display spec '0x270.3mm': sizes must be positive");
  }
  EXPECT_THROW(DisplayGeometry::parse("1280x1024px,337.9x270.3mm"), InputError);
  EXPECT_THROW(DisplayGeometry::parse("1280x1024px,337.9x270.3mm,-5mm"), InputError);
  EXPECT_THROW(DisplayGeometry::parse("1280.5x1024px,337.9x270.3mm,600mm"), InputError);
}
