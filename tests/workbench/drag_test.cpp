// A knot dragged past the edge of the torque plot: the drag still ends when the button is let go,
// as one state for undo (the knot off the plot was not drawn, so its release went unseen and the
// drag stayed open: a later undo took back the edit before it too — found by the browser test).
#include <gtest/gtest.h>

#include "felis/session/files.hpp"
#include "fixture.hpp"

namespace felis::workbench {
namespace {
using testing::WorkbenchFixture;

TEST_F(WorkbenchFixture, AKnotDraggedOffThePlotEndsItsDragOnRelease) {
  bench->open(load_session(testing::source_dir() / "sessions" / "paper-replay.json"), {});
  frames(3);
  const double before = bench->session().controls.coefficients[1][3];
  const ImVec2 start = testing::centre_of(*bench, "knot:2:3");
  // Far below the plot: beyond its lower edge.
  const ImVec2 end(start.x, start.y + 400.0f);
  testing::move_to(*bench, start);
  testing::set_button(*bench, true);
  for (int i = 1; i <= 4; ++i) {
    testing::move_to(*bench,
                     ImVec2(start.x, start.y + (end.y - start.y) * static_cast<float>(i) / 4));
  }
  ASSERT_TRUE(bench->dragged_knot().has_value());
  testing::set_button(*bench, false);  // released
  frames(1);
  EXPECT_FALSE(bench->dragged_knot().has_value()) << "the drag did not end on release";
  const double after = bench->session().controls.coefficients[1][3];
  EXPECT_LT(after, before);
  ASSERT_TRUE(bench->document().can_undo());
  bench->undo();
  EXPECT_EQ(bench->session().controls.coefficients[1][3], before);
}

}  // namespace
}  // namespace felis::workbench
