// Results that stay true (issue 22, items 4 and 6): what a saved session says about its result is
// the evaluation of its own controls under its own settings, whatever was edited after the run;
// the run's best is saved beside it, and the run still continues exactly. The verdict and the
// terminal table say the same thing about landing.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/workbench/script.hpp"
#include "fixture.hpp"

namespace felis::workbench {
namespace {

using testing::WorkbenchFixture;

void show_tab(Workbench& bench, ui::Renderer& renderer, const std::string& tab) {
  ScriptPlayer player(bench, renderer, {std::filesystem::temp_directory_path(), 30.0, "tab.json"});
  player.run(parse_script("[{\"click\": \"tab:" + tab + "\"}, {\"frames\": 2}]", "tab.json"));
}

// The issue's steps through the widgets: Optimise (the preset's 500 iterations), 3 typed into the
// u1 knot at t = 1.0, the penalty set to 100, Save as. The file's result is what simulating its
// controls gives, bit for bit, and the run's best is recorded apart, at other controls.
TEST_F(WorkbenchFixture, ASavedResultIsThatOfItsControlsAfterAKnotAndThePenaltyAreEdited) {
  const auto out = testing::scratch_dir("result-true");
  const auto paper = testing::source_dir() / "sessions" / "paper.json";
  bench->open(load_session(paper), paper);
  ScriptPlayer player(*bench, *renderer, {out, 600.0, "issue.json"});
  player.run(parse_script(R"([{"click": "Optimise"}, {"wait": "idle"}, {"frames": 2}])", "i.json"));
  ASSERT_EQ(bench->runner().snapshot()->iteration(), 500);
  const double run_best = bench->runner().snapshot()->best.cost;

  show_tab(*bench, *renderer, "Controls");
  testing::click(*bench, "knot-value:1:2");  // u1 at t = 2 · 0.5 s
  testing::type_text(*bench, "3");
  testing::press(*bench, keys::kEnter);
  ASSERT_EQ(bench->session().controls.coefficients[0][2], 3.0);
  // On screen: the headline J is the knots'; the run's best is said to be elsewhere.
  frames(1);
  EXPECT_EQ(bench->view_model().run_best_cost, bench->runner().snapshot()->best.cost);
  EXPECT_NE(bench->widgets().find("run-best-note"), nullptr);
  player.run(parse_script(R"([{"set": "problem.penalty", "value": 100}, {"click": "Save as"},
                              {"frames": 2}, {"key": "enter"}, {"frames": 2}])",
                          "i.json"));
  ASSERT_EQ(player.written().size(), 1u);
  const std::filesystem::path file = player.written().front();

  // What `felis simulate` computes for the file: its controls under its settings.
  const Session saved = load_session(file);
  ASSERT_EQ(saved.problem.penalty, 100.0);
  ASSERT_EQ(saved.controls.coefficients[0][2], 3.0);
  const Evaluation simulated = make_problem(saved).evaluate(decision_vector(saved));
  ASSERT_TRUE(saved.result.has_value());
  // The loader recomputes: the file itself must already say it, so read its text as well.
  const Json doc = Json::parse(io::read_file(file, io::kMaxSessionBytes, "a session").text);
  const Json& result = doc["result"];
  EXPECT_EQ(result["J"].get<double>(), simulated.cost)
      << "energy " << result["energy"] << ", run_best " << result.value("run_best", Json()).dump();
  EXPECT_EQ(result["energy"].get<double>(), simulated.energy);
  for (int i = 0; i < kStateDim; ++i) {
    EXPECT_EQ(result["xT"][static_cast<std::size_t>(i)].get<double>(), simulated.final_state[i]);
    EXPECT_EQ(result["terminal_error"][static_cast<std::size_t>(i)].get<double>(),
              simulated.terminal_error[i]);
  }
  EXPECT_FALSE(saved.result->stale_on_load.has_value()) << "validate would call it stale";
  // The run's best, apart and labelled: the swarm's global best under τ = 100.
  ASSERT_TRUE(result.contains("run_best"));
  EXPECT_FALSE(result["run_best"]["at_controls"].get<bool>());
  ASSERT_TRUE(saved.result->swarm.has_value());
  Session at_best = saved;
  set_decision_vector(at_best, saved.result->swarm->global_best);
  const Evaluation best = make_problem(at_best).evaluate(saved.result->swarm->global_best);
  EXPECT_EQ(result["run_best"]["J"].get<double>(), best.cost);
  EXPECT_EQ(result["run_best"]["knots"].get<std::vector<std::vector<double>>>()[0],
            at_best.controls.coefficients[0]);
  EXPECT_NE(result["run_best"]["J"].get<double>(), result["J"].get<double>());
  // What the Run tab called the run's best then is J at τ = 194.85; at τ = 100 it is lower.
  EXPECT_LT(best.cost, run_best);

  // The run continues exactly after the save and a reload: 5 more from the file equal 5 more
  // from the workbench that saved it.
  player.run(parse_script(R"([{"set": "optimizer.iterations", "value": 5}, {"click": "Continue"},
                              {"wait": "idle"}])",
                          "c.json"));
  const Swarm continued = *bench->runner().snapshot()->swarm();
  bench->open(load_session(file), file);
  frames(2);
  EXPECT_FALSE(bench->modified());
  EXPECT_EQ(bench->session().controls.coefficients, saved.controls.coefficients);
  player.run(parse_script(R"([{"set": "optimizer.iterations", "value": 5}, {"click": "Continue"},
                              {"wait": "idle"}])",
                          "c.json"));
  ASSERT_TRUE(bench->runner().snapshot()->has_swarm());
  EXPECT_EQ(bench->runner().snapshot()->swarm()->iteration, 505);
  EXPECT_TRUE(*bench->runner().snapshot()->swarm() == continued);
  std::filesystem::remove_all(out);
}

// A file whose stored result was stale (written by felis f99cd41 in the issue's way) opens with
// the truth shown and the status line saying what the file claimed; saved again it is true.
TEST_F(WorkbenchFixture, AStaleFileOpensWithTheTruthAndSaysWhatItClaimed) {
  const auto stale =
      testing::source_dir() / "tests" / "reliability" / "versions" / "v1-stale-result.json";
  bench->open(load_session(stale), stale);
  frames(2);
  EXPECT_NE(bench->status().find("v1-stale-result.json: the stored result was not that of its "
                                 "controls: it said J = 146.987"),
            std::string::npos)
      << bench->status();
  const Session shown = bench->session();
  EXPECT_EQ(bench->view_model().evaluation.cost,
            make_problem(shown).evaluate(decision_vector(shown)).cost);
  const Session saved = parse_session(dump_session(bench->session_with_run()), "again");
  ASSERT_TRUE(saved.result.has_value());
  EXPECT_FALSE(saved.result->stale_on_load.has_value());
  EXPECT_EQ(saved.result->cost, bench->view_model().evaluation.cost);
  EXPECT_NEAR(saved.result->run_best->cost, 146.987, 1e-3);
}

// What the results panel adds after a knot is edited (the run's best, at other knots) fits at the
// smallest window with everything else on the Run tab.
TEST(ResultsLayout, TheRunsBestBesideAnEditedKnotFitsAt800x600) {
  ui::RendererOptions options;
  options.backend.kind = ui::BackendKind::kHeadless;
  options.backend.width = 800;
  options.backend.height = 600;
  ui::Renderer renderer(options);
  auto bench = testing::short_run_workbench(renderer, 1.0);
  testing::optimise_and_show(*bench);
  ASSERT_TRUE(bench->set_knot(0, 2, 3.0));
  for (int i = 0; i < 3; ++i) testing::input(*bench, {});
  EXPECT_TRUE(std::isfinite(bench->view_model().run_best_cost));
  bench->frame();
  ASSERT_NE(bench->widgets().find("run-best-note"), nullptr);
  EXPECT_EQ(testing::layout_problems(*bench), "");
  bench->end_frame();
}

}  // namespace
}  // namespace felis::workbench
