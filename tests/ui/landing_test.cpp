// "Landed" on screen (issue 22, item 6): the verdict and the terminal table's colours come from the
// engine's one definition (felis/problem.hpp: landing), so the verdict is green exactly when no
// error cell is red — checked on what ImGui draws, over the issue's case, the optimum and
// perturbations of it.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "felis/ui/dashboard.hpp"
#include "felis/ui/renderer.hpp"
#include "test_support.hpp"

namespace felis::ui {
namespace {

// Table I's optimum (pso+polish, J = 34.4771; its largest error is ψ's −0.068) without the fixed
// zero ends, and the issue's knots: Table I's PSO optimum of seed 1 with u2's knot 3 dragged to 6
// (J = 1.5e5, χ2(T) = −3.024 where x_f says +π: the old verdict wrapped it by 2π and said LANDED).
Eigen::VectorXd optimum() {
  Eigen::VectorXd z(12);
  z << 0.9283920179374849, 4.452013948565651, 5.283054305092563, 0.1418788815159844,
      -2.5367776440243577, 1.07166225381486, 0.09494811899289948, 1.5310252341018498,
      -2.5367776672529936, 1.0716623020193543, 0.09494810734543953, 1.5310252292837567;
  return z;
}

Eigen::VectorXd issue_drag() {
  Eigen::VectorXd z(12);
  z << -0.35471301412124107, -1.9243623194171078, 12.615074137375471, 6.063943272217602,
      -1.2998752367691637, 3.6164815503988645, 6.0, 5.215307405019429, -1.253376689449799,
      -0.6581330687545422, -0.9876242985031287, 2.6279429514771353;
  return z;
}

// The colours of the text ImGui drew in one frame, per window: the verdict's and the table's.
struct Drawn {
  std::set<ImU32> verdict;
  std::set<ImU32> table;
  std::string verdict_text;
};

Drawn draw(Renderer& renderer, const ViewModel& view, AngleUnit unit) {
  Drawn drawn;
  renderer.new_frame();
  const auto window = [&](const char* name, float y, const std::function<void()>& body) {
    ImGui::SetNextWindowPos(ImVec2(0, y));
    ImGui::SetNextWindowSize(ImVec2(1280, 200));
    ImGui::Begin(name, nullptr, ImGuiWindowFlags_NoDecoration);
    body();
    ImGui::End();
  };
  window("verdict", 0, [&] { draw_verdict(view, unit); });
  window("table", 200, [&] { draw_terminal_state(view, unit, TableLayout::kColumns); });
  renderer.render();
  const ImDrawData& data = *ImGui::GetDrawData();
  for (int i = 0; i < data.CmdListsCount; ++i) {
    const ImDrawList& list = *data.CmdLists[i];
    const std::string owner = list._OwnerName != nullptr ? list._OwnerName : "";
    std::set<ImU32>* into = owner == "verdict" ? &drawn.verdict
                            : owner == "table" ? &drawn.table
                                               : nullptr;
    if (into == nullptr) continue;
    for (const ImDrawVert& v : list.VtxBuffer) into->insert(v.col);
  }
  renderer.end_frame();
  return drawn;
}

class Landing : public ::testing::Test {
 protected:
  Landing() : renderer_(make()) {}
  static Renderer make() {
    RendererOptions options;
    options.backend.kind = BackendKind::kHeadless;
    options.backend.width = 1280;
    options.backend.height = 400;
    return Renderer(options);
  }
  Renderer renderer_;
};

TEST_F(Landing, TheIssuesDragIsNotLandedAndChi2IsRed) {
  const ViewModel view = make_view_model(test::paper_problem(), issue_drag());
  ASSERT_TRUE(view.evaluation.feasible());
  EXPECT_NEAR(view.evaluation.final_state[kEuler2], -3.024, 1e-3);
  EXPECT_GT(view.evaluation.cost, 1e5);
  EXPECT_FALSE(landed(view));
  EXPECT_EQ(grade_terminal_error(view.evaluation.terminal_error[kEuler2]), TerminalGrade::kOff);
  EXPECT_EQ(error_colour(view.evaluation.terminal_error[kEuler2]), kBadColour);
  const Drawn drawn = draw(renderer_, view, AngleUnit::kRadians);
  EXPECT_TRUE(drawn.verdict.count(kBadColour)) << "the verdict is not red";
  EXPECT_FALSE(drawn.verdict.count(kGoodColour)) << "the verdict is green";
  EXPECT_TRUE(drawn.table.count(kBadColour));
}

TEST_F(Landing, TheOptimumLands) {
  const ViewModel view = make_view_model(test::paper_problem(), optimum());
  EXPECT_NEAR(view.evaluation.cost, 34.4771, 1e-4);
  const felis::Landing l = landing(view.evaluation);
  EXPECT_TRUE(l.landed);
  EXPECT_EQ(l.worst, kBend);
  EXPECT_NEAR(l.worst_error, -0.068, 1e-3);
  const Drawn drawn = draw(renderer_, view, AngleUnit::kRadians);
  EXPECT_TRUE(drawn.verdict.count(kGoodColour));
  EXPECT_FALSE(drawn.table.count(kBadColour));
  EXPECT_TRUE(drawn.table.count(kNearColour));  // ψ's 0.068 is near, not on target
}

// Over perturbations of the optimum that land, land nearly, or miss in one component or many:
// the verdict is green exactly when no error is red, in both angle units; and χ2 a whole turn
// away from π (what wrapping would call landed) is off.
TEST_F(Landing, TheVerdictAndTheTableNeverDisagree) {
  int landed_count = 0;
  int missed_count = 0;
  for (const double scale : {0.0, 0.002, 0.01, 0.03, 0.1, 0.3, 1.0}) {
    for (int k = 0; k < 12; k += 3) {
      Eigen::VectorXd z = optimum();
      z[k] += scale * (k % 2 == 0 ? 1.0 : -1.0) * 5.0;
      z[(k + 5) % 12] -= scale * 2.0;
      const ViewModel view = make_view_model(test::paper_problem(), z);
      bool any_off = false;
      for (int i = 0; i < kStateDim; ++i) {
        any_off = any_off || error_colour(view.evaluation.terminal_error[i]) == kBadColour;
      }
      const bool said = landed(view);
      (said ? landed_count : missed_count) += 1;
      EXPECT_EQ(said, view.evaluation.feasible() && !any_off) << scale << " " << k;
      for (const AngleUnit unit : {AngleUnit::kRadians, AngleUnit::kDegrees}) {
        const Drawn drawn = draw(renderer_, view, unit);
        EXPECT_EQ(drawn.verdict.count(kGoodColour) > 0, said) << scale << " " << k;
        EXPECT_EQ(drawn.table.count(kBadColour) > 0, any_off) << scale << " " << k;
        if (view.evaluation.feasible()) {
          EXPECT_NE(drawn.verdict.count(kGoodColour) > 0, any_off);
        }
      }
    }
  }
  EXPECT_GT(landed_count, 0);
  EXPECT_GT(missed_count, 0);

  // The same motion with the target's χ2 moved by −2π: wrapped it is the same attitude, but the
  // cost sees an error of 2π, and so does the verdict.
  ProblemSettings turned;
  turned.target[kEuler2] -= 2.0 * kPi;
  const FlipProblem problem(ModelParams{}, turned,
                            std::make_shared<CubicSplineBasis>(2.5, 5, true));
  const ViewModel view = make_view_model(problem, optimum());
  EXPECT_FALSE(landed(view));
  EXPECT_EQ(landing(view.evaluation).worst, kEuler2);
  EXPECT_GT(view.evaluation.cost, 34.4771 + 194.85 * 6.0);
}

}  // namespace
}  // namespace felis::ui
