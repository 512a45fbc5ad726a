// What the window and the frames show is in units of the confining pressure P (SPEC "Units"):
// with P = 10 the stress panel and the caption must read the same as at P = 1.
#include <gtest/gtest.h>

#include "render/plots.hpp"

using namespace couette;

namespace {
Snapshot cell_at_pressure(double P) {
  Snapshot s;
  s.annular = true;
  s.Ri = 10;
  s.Ro = 30;
  s.P = P;
  s.S = 0.5 * P; // S/P = 0.5
  s.V_theta = 1;
  s.profiles.names = {"r", "sigma_rr", "sigma_rt"};
  s.profiles.columns = {
      {10, 15, 20}, {P, P, P}, {0.5 * P, 0.5 * P * (10.0 / 15) * (10.0 / 15), 0.5 * P * 0.25}};
  s.profiles.samples = 3;
  return s;
}
} // namespace

TEST(UnitsOfP, StressPanelAndReferenceAreOverP) {
  for (double P : {1.0, 10.0}) {
    const std::vector<PlotSpec> plots = profile_plots(cell_at_pressure(P), {}, false);
    const PlotSpec& st = plots.at(2);
    ASSERT_EQ(st.title, "stresses / P");
    ASSERT_GE(st.series.size(), 3u);
    for (double v : st.series[0].y) EXPECT_DOUBLE_EQ(v, 1.0) << "sigma_rr / P at P = " << P;
    EXPECT_DOUBLE_EQ(st.series[1].y.front(), 0.5) << "sigma_rt / P at the wall, P = " << P;
    // The torque balance S (Ri/r)^2 drawn from S alone, over P as well.
    EXPECT_DOUBLE_EQ(st.series[2].y.front(), 0.5) << "S/P (Ri/Ri)^2 at P = " << P;
    EXPECT_NEAR(st.series[2].y.back(), 0.5 * 0.25, 1e-12);
  }
}

TEST(UnitsOfP, CaptionShowsSOverP) {
  EXPECT_NE(caption(cell_at_pressure(10), false).find("S/P = 0.500"), std::string::npos)
      << caption(cell_at_pressure(10), false);
  EXPECT_NE(caption(cell_at_pressure(1), false).find("S/P = 0.500"), std::string::npos);
}

TEST(PlotHelp, EveryProfilePanelIsExplainedWithItsSource) {
  const std::size_t n = profile_plots(cell_at_pressure(1), {}, false).size();
  for (std::size_t k = 0; k < n; ++k) {
    const std::string h = profile_plot_help(int(k));
    EXPECT_FALSE(h.empty()) << "panel " << k;
    EXPECT_NE(h.find("SPEC"), std::string::npos) << "panel " << k << " names no SPEC section";
    EXPECT_NE(h.find("Measured"), std::string::npos)
        << "panel " << k << " says not how it is measured";
  }
}
