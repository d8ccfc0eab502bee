// Every row of docs/bad-input.md, run against the felis binary: the exact message on stderr (one
// line naming what and where), exit code 2, nothing on stdout, nothing written, the input untouched
// byte for byte. A row's message here and in the table must agree (the last test checks that).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/types.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "felis/session/format.hpp"
#include "felis_process.hpp"
#include "png_files.hpp"

namespace {

namespace fs = std::filesystem;
using felis::Json;
using felis::reliability::read_bytes;
using felis::reliability::write_bytes;

const fs::path kSourceDir = FELIS_SOURCE_DIR;

std::string preset_text() {
  return read_bytes(kSourceDir / "sessions" / "paper.json");
}
std::ptrdiff_t lines(const std::string& text) {
  return std::count(text.begin(), text.end(), '\n');
}
Json preset() {
  return Json::parse(preset_text());
}
std::string edited(const std::function<void(Json&)>& edit) {
  Json doc = preset();
  edit(doc);
  return doc.dump(2) + "\n";
}

struct BadInput {
  std::string name;  // the row's id in docs/bad-input.md
  std::function<void(const fs::path& folder)> setup;
  std::vector<std::string> args;
  std::string message;        // stderr, exactly, without the final newline
  bool unprivileged = false;  // needs file permissions to apply (run as nobody)
};

// gtest names a failing row by its id, not by its bytes.
void PrintTo(const BadInput& row, std::ostream* os) {
  *os << row.name;
}

// A session file "bad.json" with these bytes.
std::function<void(const fs::path&)> file(std::string bytes) {
  return [bytes = std::move(bytes)](const fs::path& folder) {
    write_bytes(folder / "bad.json", bytes);
  };
}
// The preset with problem.penalty written as `literal`, a number nlohmann cannot hold.
std::string with_literal(const std::string& literal) {
  std::string text = edited([](Json& d) { d["problem"]["penalty"] = "PENALTY"; });
  return text.replace(text.find("\"PENALTY\""), 9, literal);
}
std::function<void(const fs::path&)> good_file() {
  return file(preset_text());
}

// A finished study folder "d" as `--emit-jobs` leaves it once its jobs ran (the stored v1 swarm
// session as each point's output, its --json summary beside it); `edit` changes the manifest, the
// summaries or the files before they are written.
struct StudyFolder {
  Json manifest;
  std::vector<std::string> summaries;  // the text of each point's .result.json
  std::vector<std::string> outputs;    // the text of each point's .out.json
};
std::function<void(const fs::path&)> study_folder(std::size_t points,
                                                  const std::function<void(StudyFolder&)>& edit) {
  return [points, edit](const fs::path& folder) {
    const std::string output = read_bytes(fs::path(FELIS_VERSIONS_DIR) / "v1-swarm.json");
    const Json cost = Json::parse(output)["result"]["J"];
    StudyFolder study;
    study.manifest = {{"study", "seeds"}, {"points", Json::array()}};
    for (std::size_t i = 0; i < points; ++i) {
      const std::string stem = "point-000" + std::to_string(i);
      study.manifest["points"].push_back({{"session", stem + ".json"},
                                          {"output", stem + ".out.json"},
                                          {"result", stem + ".result.json"}});
      study.summaries.push_back(Json({{"J", cost}, {"seconds", 1.5}}).dump(2) + "\n");
      study.outputs.push_back(output);
    }
    edit(study);
    fs::create_directory(folder / "d");
    write_bytes(folder / "d" / "base.json", preset_text());
    write_bytes(folder / "d" / "study.json", study.manifest.dump(2) + "\n");
    for (std::size_t i = 0; i < points; ++i) {
      const std::string stem = "point-000" + std::to_string(i);
      write_bytes(folder / "d" / (stem + ".out.json"), study.outputs[i]);
      write_bytes(folder / "d" / (stem + ".result.json"), study.summaries[i]);
    }
  };
}
// A "bad.png" with these bytes (issue 12: a session inside a PNG).
std::function<void(const fs::path&)> png_file(std::string bytes) {
  return [bytes = std::move(bytes)](const fs::path& folder) {
    write_bytes(folder / "bad.png", bytes);
  };
}
// bytes with the byte at `at` changed.
std::string flipped(std::string bytes, std::size_t at) {
  bytes[at] = static_cast<char>(bytes[at] ^ 0x20);
  return bytes;
}
// "[" × depth, then "]" × depth.
std::string nested(std::size_t depth) {
  return std::string(depth, '[') + std::string(depth, ']');
}
// The preset with `text` as the raw JSON of ui.
std::string with_ui(const std::string& text) {
  std::string doc = edited([](Json& d) { d["ui"] = "UI"; });
  return doc.replace(doc.find("\"UI\""), 4, text);
}

const std::vector<BadInput>& cases() {
  static const std::vector<BadInput> table = {
      // [SECTION] the bytes
      {"invalid-json",
       file("{\"format\": \"felis-session\",\n \"version\": 1,,\n}\n"),
       {"validate", "bad.json"},
       "felis: error: bad.json: invalid JSON at line 2, column 15: syntax error while parsing "
       "object key - unexpected ','; expected string literal"},
      {"truncated",
       file(preset_text().substr(0, preset_text().size() / 2)),
       {"validate", "bad.json"},
       "felis: error: bad.json: invalid JSON at line 20, column 13: syntax error while parsing "
       "object key - invalid string: missing closing quote; last read: '\"max_s'; expected string "
       "literal"},
      {"empty",
       file(""),
       {"validate", "bad.json"},
       "felis: error: bad.json: empty: a session is a JSON object {\"format\": \"felis-session\", "
       "...}"},
      {"binary",
       file(std::string("\x1f\x8b\x08\0\0\0\0\0", 8)),
       {"validate", "bad.json"},
       "felis: error: bad.json: invalid JSON at line 1, column 4: a NUL byte (a binary or damaged "
       "file)"},
      {"nul-after-document",
       file(preset_text() + std::string("\0trailing bytes", 15)),
       {"validate", "bad.json"},
       "felis: error: bad.json: invalid JSON at line " + std::to_string(lines(preset_text()) + 1) +
           ", column 1: a NUL byte (a binary or damaged file)"},
      {"wrong-root",
       file("[1, 2, 3]\n"),
       {"validate", "bad.json"},
       "felis: error: bad.json: expected a JSON object {\"format\": \"felis-session\", ...}, got "
       "[1,2,3]"},
      {"wrong-format",
       file("{\"format\": \"felis-scene\", \"version\": 1}\n"),
       {"validate", "bad.json"},
       "felis: error: bad.json: /format: expected \"felis-session\", got \"felis-scene\""},
      // [SECTION] keys
      {"misspelt-key",
       file(edited([](Json& d) {
         d["problem"]["penalt"] = d["problem"]["penalty"];
         d["problem"].erase("penalty");
       })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /problem/penalt: unknown key \"penalt\" (did you mean "
       "\"penalty\"?)"},
      {"unknown-key",
       file(edited([](Json& d) { d["problem"]["colour"] = "red"; })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /problem/colour: unknown key \"colour\" (known here: T, dt, x0, "
       "xf, penalty, integrator, dopri5)"},
      {"control-character-in-key",
       file(edited([](Json& d) { d["problem"]["pen\nalty\u0001"] = 1; })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /problem/pen\\nalty\\u0001: unknown key \"pen\\nalty\\u0001\" "
       "(did you mean \"penalty\"?)"},
      {"missing-format",
       file("{\"version\": 1}\n"),
       {"validate", "bad.json"},
       "felis: error: bad.json: /format: missing: a session starts with \"format\": "
       "\"felis-session\""},
      {"missing-version",
       file("{\"format\": \"felis-session\"}\n"),
       {"validate", "bad.json"},
       "felis: error: bad.json: /version: missing"},
      {"missing-result-key",
       file(edited([](Json& d) {
         d["result"] = {{"J", 1.0}, {"energy", 0.5}, {"xT", std::vector<double>(9, 0.0)}};
       })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /result/terminal_error: missing"},
      {"run-best-knot-count",
       file(edited([](Json& d) {
         const std::vector<double> knots(6, 0.0);
         d["result"] = {{"J", 1.0},
                        {"energy", 0.5},
                        {"terminal_error", std::vector<double>(9, 0.0)},
                        {"xT", std::vector<double>(9, 0.0)},
                        {"run_best",
                         {{"at_controls", true},
                          {"J", 1.0},
                          {"energy", 0.5},
                          {"terminal_error", std::vector<double>(9, 0.0)},
                          {"xT", std::vector<double>(9, 0.0)},
                          {"knots", {std::vector<double>(5, 0.0), knots, knots}}}}};
       })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /result/run_best/knots/0: expected an array of 6 numbers, got 5"},
      // [SECTION] types and lengths
      {"wrong-type",
       file(edited([](Json& d) { d["model"]["I1"] = "heavy"; })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /model/I1: expected a number in (0, 1000000], got \"heavy\""},
      {"wrong-type-integer",
       file(edited([](Json& d) { d["controls"]["intervals"] = 5.5; })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /controls/intervals: expected an integer in [2, 1000], got 5.5"},
      {"short-array",
       file(edited([](Json& d) { d["problem"]["x0"].erase(8); })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /problem/x0: expected an array of 9 numbers, got 8"},
      {"knot-count",
       file(edited([](Json& d) { d["controls"]["knots"][1].push_back(0); })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /controls/knots/1: expected 6 numbers (N + 1 knot values for N = "
       "5), got 7"},
      // [SECTION] numbers
      {"non-finite",
       file(with_literal("1e999")),
       {"validate", "bad.json"},
       "felis: error: bad.json: /problem/penalty: expected a finite number, got 1e999"},
      {"absurd-number",
       file(edited([](Json& d) { d["model"]["I1"] = 1e308; })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /model/I1: expected a number in (0, 1000000], got 1e+308"},
      {"negative-zero-duration",
       file(edited([](Json& d) { d["problem"]["T"] = -0.0; })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /problem/T: expected a number in (0, 1000], got -0.0"},
      {"negative-zero-bending",
       file(edited([](Json& d) { d["problem"]["x0"][0] = -0.0; })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /problem/x0/0: expected a number in (0, π) (or an angle such as "
       "\"7pi/12\"), got -0.0"},
      {"huge-seed",
       file(edited([](Json& d) { d["optimizer"]["pso"]["seed"] = -1; })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /optimizer/pso/seed: expected an integer in [0, 2^64 - 1], got -1"},
      // [SECTION] the model's domain and the problem's settings
      {"psi-outside",
       file(edited([](Json& d) { d["problem"]["x0"][0] = "pi"; })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /problem/x0/0: expected a number in (0, π) (or an angle such as "
       "\"7pi/12\"), got \"pi\""},
      {"chi3-outside",
       file(edited([](Json& d) { d["problem"]["x0"][5] = "pi/2"; })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /problem/x0/5: expected a number in (-π/2, π/2) (or an angle such "
       "as \"7pi/12\"), got \"pi/2\""},
      {"dt-above-T",
       file(edited([](Json& d) { d["problem"]["dt"] = 3.0; })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /problem/dt: T = 2.5 s is not a whole number of steps dt = 3 s "
       "(T/dt = 0.833333333); choose dt so that T/dt is an integer"},
      {"dt-not-divisor",
       file(edited([](Json& d) { d["problem"]["dt"] = 0.07; })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /problem/dt: T = 2.5 s is not a whole number of steps dt = 0.07 s "
       "(T/dt = 35.7142857); choose dt so that T/dt is an integer"},
      {"negative-penalty",
       file(edited([](Json& d) { d["problem"]["penalty"] = -1.0; })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /problem/penalty: expected a number in [0, 1000000], got -1.0"},
      {"nonzero-fixed-end",
       file(edited([](Json& d) { d["controls"]["knots"][0][0] = 1.5; })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /controls/knots/0/0: expected 0: controls.zero_ends fixes the "
       "first and last knot values, got 1.5"},
      // [SECTION] sizes that would exhaust memory
      {"huge-intervals",
       file(edited([](Json& d) { d["controls"]["intervals"] = 100000000; })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /controls/intervals: expected an integer in [2, 1000], got "
       "100000000"},
      {"huge-particles",
       file(edited([](Json& d) { d["optimizer"]["pso"]["particles"] = 2000000000; })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /optimizer/pso/particles: expected an integer in [1, 100000], got "
       "2000000000"},
      {"huge-steps",
       file(edited([](Json& d) {
         d["problem"]["T"] = 1000.0;
         d["problem"]["dt"] = 0.0001;
       })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /problem/dt: T/dt = 1e+07 steps is more than the limit of 1000000"},
      {"huge-stage-table",
       file(edited([](Json& d) {
         // N = 100 keeps the spline's set-up quick; 99 × 500001 stage values exceed the limit.
         d["problem"]["dt"] = 0.00001;
         d["controls"]["intervals"] = 100;
         d["controls"].erase("knots");
       })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /problem: the input table would hold 99 coefficients × 500001 "
       "stage times, more than the limit of 20000000 values: use fewer knots or a larger dt"},
      // [SECTION] versions
      {"future-version",
       file(edited([](Json& d) { d["version"] = 2; })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /version: version 2 is newer than this felis understands (1): "
       "update felis"},
      {"version-zero",
       file(edited([](Json& d) { d["version"] = 0; })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /version: expected a version >= 1, got 0"},
      // [SECTION] files
      {"missing-file",
       [](const fs::path&) {},
       {"validate", "nothing.json"},
       "felis: error: nothing.json: cannot read: No such file or directory"},
      {"directory",
       [](const fs::path& folder) { fs::create_directory(folder / "folder.json"); },
       {"validate", "folder.json"},
       "felis: error: folder.json: cannot read: is a directory"},
      {"unreadable-file",
       [](const fs::path& folder) {
         write_bytes(folder / "bad.json", preset_text());
         fs::permissions(folder / "bad.json", fs::perms::none);
       },
       {"validate", "bad.json"},
       "felis: error: bad.json: cannot read: Permission denied",
       true},
      {"fifo",
       [](const fs::path& folder) { ::mkfifo((folder / "bad.json").c_str(), 0644); },
       {"validate", "bad.json"},
       "felis: error: bad.json: empty: a session is a JSON object {\"format\": \"felis-session\", "
       "...}"},
      // [SECTION] outputs
      {"output-missing-folder",
       good_file(),
       {"optimize", "bad.json", "--iterations", "1", "-o", "missing/out.json"},
       "felis: error: missing/out.json: cannot write: the folder missing does not exist"},
      {"output-read-only-folder",
       [](const fs::path& folder) {
         write_bytes(folder / "bad.json", preset_text());
         fs::create_directory(folder / "read-only");
         fs::permissions(folder / "read-only", fs::perms::owner_read | fs::perms::owner_exec |
                                                   fs::perms::group_read | fs::perms::group_exec |
                                                   fs::perms::others_read | fs::perms::others_exec);
       },
       {"optimize", "bad.json", "--iterations", "1", "-o", "read-only/out.json"},
       "felis: error: read-only/out.json: cannot write in the folder read-only: Permission denied",
       true},
      {"output-is-directory",
       [](const fs::path& folder) {
         write_bytes(folder / "bad.json", preset_text());
         fs::create_directory(folder / "out");
       },
       {"optimize", "bad.json", "--iterations", "1", "-o", "out"},
       "felis: error: out: cannot write: is a directory"},
      {"csv-missing-folder",
       good_file(),
       {"simulate", "bad.json", "--csv", "missing/trajectory.csv"},
       "felis: error: missing/trajectory.csv: cannot write: the folder missing does not exist"},
      // [SECTION] the command line
      {"no-command",
       good_file(),
       {},
       "felis: error: A subcommand is required (felis --help shows the usage)"},
      {"unknown-command",
       good_file(),
       {"optimise", "bad.json"},
       "felis: error: unknown command \"optimise\" (did you mean \"optimize\"?)"},
      {"unknown-option",
       good_file(),
       {"validate", "bad.json", "--fast"},
       "felis: error: validate: The following argument was not expected: --fast (felis validate "
       "--help shows its usage)"},
      {"missing-argument",
       good_file(),
       {"simulate"},
       "felis: error: simulate: SESSION is required (felis simulate --help shows its usage)"},
      {"iterations-negative",
       good_file(),
       {"optimize", "bad.json", "--iterations", "-5"},
       "felis: error: optimize: --iterations: Value -5 not in range 0 to 1000000 (felis optimize "
       "--help shows its usage)"},
      {"iterations-not-a-number",
       good_file(),
       {"optimize", "bad.json", "--iterations", "many"},
       "felis: error: optimize: --iterations: Value many not in range 0 to 1000000 (felis "
       "optimize --help shows its usage)"},
      {"threads-too-many",
       good_file(),
       {"optimize", "bad.json", "--threads", "5000"},
       "felis: error: optimize: --threads: Value 5000 not in range 0 to 1024 (felis optimize "
       "--help shows its usage)"},
      {"seed-not-a-number",
       good_file(),
       {"optimize", "bad.json", "--seed", "-3"},
       "felis: error: --seed: expected an integer in [0, 2^64 - 1], got \"-3\""},
      {"integrator-unknown",
       good_file(),
       {"simulate", "bad.json", "--integrator", "euler"},
       "felis: error: simulate: --integrator: euler not in {rk4,dopri5} (felis simulate --help "
       "shows its usage)"},
      {"set-unknown-key",
       good_file(),
       {"simulate", "bad.json", "--set", "problem.penalt=3"},
       "felis: error: --set problem.penalt: unknown parameter (did you mean \"problem.penalty\"?)"},
      {"set-bad-value",
       good_file(),
       {"simulate", "bad.json", "--set", "problem.dt=fast"},
       "felis: error: --set problem.dt: expected a number in (0, 10], got \"fast\""},
      {"set-outside-range",
       good_file(),
       {"simulate", "bad.json", "--set", "problem.x0.0=4"},
       "felis: error: --set problem.x0.0: expected a number in (0, π) (or an angle such as "
       "\"7pi/12\"), got \"4\""},
      {"set-no-equals",
       good_file(),
       {"simulate", "bad.json", "--set", "problem.dt"},
       "felis: error: --set problem.dt: expected key=value, e.g. problem.penalty=100"},
      // [SECTION] round two: plots of any length
      // [SECTION] round two: JSON nesting, validation and messages
      {"deep-nesting",
       file(nested(100000)),
       {"validate", "bad.json"},
       "felis: error: bad.json: invalid JSON at line 1, column 65: nested deeper than 64 arrays "
       "and objects"},
      {"deep-nesting-in-ui",
       file(with_ui("{\"view\": " + nested(100000) + "}")),
       {"validate", "bad.json"},
       "felis: error: bad.json: invalid JSON at line 94, column 80: nested deeper than 64 arrays "
       "and objects"},
      {"deep-nesting-in-study",
       study_folder(1, [](StudyFolder& s) { s.summaries[0] = nested(100000); }),
       {"study", "collect", "d"},
       "felis: error: d/point-0000.result.json: invalid JSON at line 1, column 65: nested deeper "
       "than 64 arrays and objects (did its job fail?)"},
      {"swarm-too-large",
       file(
           edited([](Json& d) {
             d["controls"]["intervals"] = 1000;
             d["controls"].erase("knots");
             d["optimizer"]["pso"]["particles"] = 100000;
           })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /optimizer/pso/particles: a swarm of 100000 particles in 2997 "
       "dimensions holds 2.997e+08 values per matrix, more than the limit of 1e+07"},
      {"study-swarm-too-large",
       file(
           edited([](Json& d) {
             d["controls"]["intervals"] = 1000;
             d["controls"].erase("knots");
             d["optimizer"]["pso"]["particles"] = 100000;
           })),
       {"study", "seeds", "bad.json", "--seeds", "1..2", "--out", "out"},
       "felis: error: bad.json: /optimizer/pso/particles: a swarm of 100000 particles in 2997 "
       "dimensions holds 2.997e+08 values per matrix, more than the limit of 1e+07"},
      {"polish-with-dopri5",
       file(
           edited([](Json& d) {
             d["problem"]["integrator"] = "dopri5";
             d["optimizer"]["method"] = "pso+polish";
           })),
       {"optimize", "bad.json", "--iterations", "1"},
       "felis: error: bad.json: /optimizer/method: \"pso+polish\" polishes with the gradients of "
       "the RK4 steps, but problem.integrator is dopri5: use rk4 or the method \"pso\""},
      {"study-point-invalid",
       file(edited([](Json& d) { d["problem"]["integrator"] = "dopri5"; })),
       {"study", "duration", "bad.json", "--steps", "1", "--starts", "1", "--out", "out"},
       "felis: error: bad.json: /optimizer/method: \"pso+polish\" polishes with the gradients of "
       "the RK4 steps, but problem.integrator is dopri5: use rk4 or the method \"pso\" (in point 0 "
       "of the study)"},
      {"study-tau-out-of-range",
       good_file(),
       {"study", "penalty", "bad.json", "--tau", "10..1e9", "--steps", "2", "--out", "out"},
       "felis: error: bad.json: /problem/penalty: expected a number in [0, 1000000], got 1e+09 "
       "(in point 1 of the study)"},
      {"huge-angle",
       file(edited([](Json& d) { d["problem"]["x0"][1] = 1e308; })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /problem/x0/1: expected a number in [-32π, 32π] (or an angle such "
       "as \"7pi/12\"), got 1e+308"},
      {"huge-rate",
       good_file(),
       {"simulate", "bad.json", "--set", "problem.xf.7=1e6"},
       "felis: error: --set problem.xf.7: expected a number in [-1000, 1000], got \"1e6\""},
      {"torque-limit-zero",
       good_file(),
       {"study", "duration", "bad.json", "--torque-limit", "0"},
       "felis: error: study: --torque-limit: expected a number in (0, 1000000], got 0 (felis "
       "study --help shows its usage)"},
      {"long-unknown-key",
       file(edited([](Json& d) { d[std::string(10'000'000, 'k')] = 1; })),
       {"validate", "bad.json"},
       "felis: error: bad.json: /" + std::string(60, 'k') + "…: unknown key \"" +
           std::string(60, 'k') +
           "…\" (known here: model, problem, controls, optimizer, format, version, description, "
           "result, ui)"},
      {"long-set-value",
       good_file(),
       {"simulate", "bad.json", "--set", "problem.dt=" + std::string(100000, '9')},
       "felis: error: --set problem.dt: expected a number in (0, 10], got \"" +
           std::string(60, '9') + "…\""},
      {"long-range-option",
       good_file(),
       {"study", "penalty", "bad.json", "--tau", std::string(500, '1'), "--out", "out"},
       "felis: error: --tau: expected a..b with numbers 0 < a <= b, got '" + std::string(60, '1') +
           "…'"},
      {"time-beyond-double",
       good_file(),
       {"render", "bad.json", "--time", "1e400", "-o", "x.png"},
       "felis: error: render: --time: expected a number of seconds, got 1e400 (felis render "
       "--help shows its usage)"},
      {"collect-duplicate-file",
       study_folder(
           1, [](StudyFolder& s) { s.manifest["points"].push_back(s.manifest["points"][0]); }),
       {"study", "collect", "d"},
       "felis: error: d/study.json: /points/1/output: \"point-0000.out.json\" is already named at "
       "/points/0/output"},
      {"collect-duplicate-point",
       study_folder(2, [](StudyFolder&) {}),
       {"study", "collect", "d"},
       "felis: error: d/study.json: /points/1: the same point as /points/0 (its session differs "
       "only in its result)"},
      {"collect-cost-not-a-number",
       study_folder(1,
                    [](StudyFolder& s) {
                      s.summaries[0] = Json({{"J", "big"}, {"seconds", 1.5}}).dump();
                    }),
       {"study", "collect", "d"},
       "felis: error: d/point-0000.result.json: /J: expected a number (the --json summary of "
       "optimize), got \"big\""},
      {"collect-number-out-of-range",
       study_folder(1, [](StudyFolder& s) { s.summaries[0] = R"({"J": 1e999, "seconds": 1.5})"; }),
       {"study", "collect", "d"},
       "felis: error: d/point-0000.result.json: /J: expected a finite number, got 1e999 (did its "
       "job fail?)"},
      {"collect-starts-overflow",
       study_folder(1,
                    [](StudyFolder& s) {
                      s.manifest["study"] = "duration";
                      s.manifest["starts"] = 99999999999;
                    }),
       {"study", "collect", "d"},
       "felis: error: d/study.json: /starts: expected a whole number of starts per point, in [1, "
       "1000]"},
      {"collect-continuation-not-boolean",
       study_folder(1,
                    [](StudyFolder& s) {
                      s.manifest["study"] = "penalty";
                      s.manifest["continuation"] = "yes";
                    }),
       {"study", "collect", "d"},
       "felis: error: d/study.json: /continuation: expected true or false, got \"yes\""},
      // [SECTION] round two: optimiser divergence, signals and exit codes
      {"polish-needs-rk4",
       good_file(),
       {"optimize", "bad.json", "--method", "pso+polish", "--set", "problem.integrator=dopri5",
        "--iterations", "5"},
       "felis: error: --set optimizer.method: the session is invalid with this value: "
       "/optimizer/method: \"pso+polish\" polishes with the gradients of the RK4 steps, but "
       "problem.integrator is dopri5: use rk4 or the method \"pso\""},
      // The polish's settings are parameters (issue 14).
      {"polish-setting-out-of-range",
       good_file(),
       {"optimize", "bad.json", "--set", "optimizer.polish.max_rounds=0", "-o", "out.json"},
       "felis: error: --set optimizer.polish.max_rounds: expected an integer in [1, 100000], got "
       "\"0\""},
      // The stagnation hand-over of pso+polish (issue 15): its three settings are parameters.
      {"handover-window-negative",
       good_file(),
       {"optimize", "bad.json", "--set", "optimizer.polish.handover_window=-1", "-o", "out.json"},
       "felis: error: --set optimizer.polish.handover_window: expected an integer in [0, 1000000], "
       "got \"-1\""},
      {"handover-rel-not-a-number",
       good_file(),
       {"optimize", "bad.json", "--set", "optimizer.polish.handover_rel=fast", "-o", "out.json"},
       "felis: error: --set optimizer.polish.handover_rel: expected a number in [0, ∞), got "
       "\"fast\""},
      {"handover-min-in-file",
       file(edited([](Json& d) { d["optimizer"]["polish"]["handover_min"] = 2.5; })),
       {"optimize", "bad.json", "-o", "out.json"},
       "felis: error: bad.json: /optimizer/polish/handover_min: expected an integer in [0, "
       "1000000], got 2.5"},
      {"polish-setting-typo",
       good_file(),
       {"optimize", "bad.json", "--set", "optimizer.polish.max_round=3", "-o", "out.json"},
       "felis: error: --set optimizer.polish.max_round: unknown parameter (did you mean "
       "\"optimizer.polish.max_rounds\"?)"},
      // mlsl's settings are parameters too (issue 15).
      {"mlsl-setting-out-of-range",
       good_file(),
       {"optimize", "bad.json", "--method", "mlsl", "--set", "optimizer.mlsl.max_evaluations=0",
        "-o", "out.json"},
       "felis: error: --set optimizer.mlsl.max_evaluations: expected an integer in [1, 10000000], "
       "got \"0\""},
      {"mlsl-tolerance-negative",
       good_file(),
       {"optimize", "bad.json", "--method", "mlsl", "--set", "optimizer.mlsl.local_ftol_rel=-1",
        "-o", "out.json"},
       "felis: error: --set optimizer.mlsl.local_ftol_rel: expected a number in [0, ∞), got "
       "\"-1\""},
      {"mlsl-setting-in-file",
       file(edited([](Json& d) { d["optimizer"]["mlsl"] = Json{{"memory", 0}}; })),
       {"optimize", "bad.json", "--method", "mlsl", "-o", "out.json"},
       "felis: error: bad.json: /optimizer/mlsl/memory: expected an integer in [1, 1000], got 0"},
      // [SECTION] round two: memory and time
      // dopri5 at rtol = atol = 1e-14 over T = 1000 s stored samples past 3.7 GB with 1e9 steps.
      {"dopri5-max-steps",
       good_file(),
       {"simulate", "bad.json", "--set", "problem.dopri5.max_steps=1000000000"},
       "felis: error: --set problem.dopri5.max_steps: expected an integer in [1, 1000000], got "
       "\"1000000000\""},
      // 240,001 frames were planned and rendered, one after another, for hours.
      {"animation-frames",
       good_file(),
       {"render", "bad.json", "--animate", "--fps", "240", "--set", "problem.T=1000", "-o",
        "frames"},
       "felis: error: --fps: 1000 s of motion at 240 fps is 240001 frames, more than the limit of "
       "10000 (lower --fps or problem.T)"},
      // ffmpeg keeps every frame of a GIF until its palette is made: 601 frames of 4 MB.
      {"gif-frame-memory",
       good_file(),
       {"render", "bad.json", "--animate", "--fps", "240", "-o", "flip.gif"},
       "felis: error: flip.gif: a GIF of 601 frames of 1280x800 holds 2.5 GB of frames in ffmpeg, "
       "more than the limit of 2 GB: write an MP4, or lower --fps or --size"},
      // 10^7 frames played for about 16 h, past the script's 600 s.
      {"script-frames",
       [](const fs::path& folder) {
         write_bytes(folder / "bad.json", preset_text());
         write_bytes(folder / "script.json", "[{\"frames\": 10000000}]\n");
       },
       {"gui", "bad.json", "--headless", "--script", "script.json", "--out", "out"},
       "felis: error: script.json: /0/frames: expected an integer in [1, 10000]"},
  // [SECTION] round two: the workbench's files
#if FELIS_HAS_GUI
      {"script-save-through-symlink",
       [](const fs::path& folder) {
         write_bytes(folder / "s.json", R"([{"save": "link/x.json"}])");
         fs::create_directory(folder / "out");
         fs::create_directory(folder / "elsewhere");
         fs::create_directory_symlink("../elsewhere", folder / "out" / "link");
       },
       {"gui", "--headless", "--script", "s.json", "--out", "out"},
       "felis: error: s.json: /0/save: out/link/x.json leaves --out out: out/link is a symlink "
       "to ../elsewhere"},
      {"script-same-output-twice",
       [](const fs::path& folder) {
         write_bytes(folder / "s.json", R"([{"snapshot": "a.png"}, {"snapshot": "a.png"}])");
       },
       {"gui", "--headless", "--script", "s.json", "--out", "out"},
       "felis: error: s.json: /1/snapshot: out/a.png is also written by /0/snapshot: give each "
       "output its own name"},
      {"script-output-is-the-script",
       [](const fs::path& folder) { write_bytes(folder / "s.json", R"([{"save": "s.json"}])"); },
       {"gui", "--headless", "--script", "s.json", "--out", "."},
       "felis: error: s.json: /0/save: ./s.json is the script itself"},
      {"script-output-control-character",
       [](const fs::path& folder) {
         write_bytes(folder / "s.json", R"([{"snapshot": "a\nb.png"}])");
       },
       {"gui", "--headless", "--script", "s.json", "--out", "out"},
       "felis: error: s.json: /0/snapshot: a file name may not hold control characters (line "
       "breaks, tabs)"},
      {"script-out-not-a-folder",
       [](const fs::path& folder) {
         write_bytes(folder / "s.json", R"([{"frames": 1}])");
         write_bytes(folder / "out.png", "not a folder");
       },
       {"gui", "--headless", "--script", "s.json", "--out", "out.png"},
       "felis: error: --out: out.png is not a folder"},
      {"script-out-dangling-symlink",
       [](const fs::path& folder) {
         write_bytes(folder / "s.json", R"([{"frames": 1}])");
         fs::create_directory_symlink("nowhere", folder / "out");
       },
       {"gui", "--headless", "--script", "s.json", "--out", "out"},
       "felis: error: --out: out is a symlink to nowhere, which does not exist"},
      {"script-recent-outside-out",
       [](const fs::path& folder) { write_bytes(folder / "s.json", R"([{"frames": 1}])"); },
       {"gui", "--headless", "--script", "s.json", "--out", "out", "--recent", "recent.txt"},
       "felis: error: --recent: recent.txt is outside --out out: a script writes only inside "
       "--out"},
#endif
      // [SECTION] round two: outputs and the safe writer
      {"swarm-too-large-to-save",
       good_file(),
       {"optimize", "bad.json", "--set", "optimizer.pso.particles=100000", "--iterations", "1"},
       "felis: error: bad.json: /optimizer/pso/particles: a swarm of 100000 particles in 12 "
       "dimensions and a history of 1 iterations would be written as up to 89 MiB, more than the "
       "64 MiB a session may hold: use fewer particles or knots"},
      {"jobs-path-with-a-line-break",
       good_file(),
       {"study", "seeds", "bad.json", "--seeds", "1..2", "--emit-jobs", "jobs\nx"},
       "felis: error: --emit-jobs: the job file's path may not hold control characters (line "
       "breaks, tabs): the job list has one command a line"},
      {"iterations-beyond-what-a-session-keeps",
       good_file(),
       {"optimize", "bad.json", "--iterations", "1000001"},
       "felis: error: optimize: --iterations: Value 1000001 not in range 0 to 1000000 (felis "
       "optimize --help shows its usage)"},
      {"output-empty-name",
       good_file(),
       {"optimize", "bad.json", "--iterations", "1", "-o", ""},
       "felis: error: -o: no file name given (leave -o out to write in place)"},
      {"output-is-symlink",
       [](const fs::path& folder) {
         write_bytes(folder / "bad.json", preset_text());
         fs::create_symlink("bad.json", folder / "link.json");
       },
       {"optimize", "bad.json", "--iterations", "1", "-o", "link.json"},
       "felis: error: link.json: cannot write: is a symbolic link (to bad.json); felis replaces "
       "files, not links: write to the file itself"},
      {"output-is-fifo",
       [](const fs::path& folder) {
         write_bytes(folder / "bad.json", preset_text());
         ::mkfifo((folder / "out.csv").c_str(), 0644);
       },
       {"simulate", "bad.json", "--csv", "out.csv"},
       "felis: error: out.csv: cannot write: is a FIFO; felis writes only regular files"},
      {"output-is-device",
       good_file(),
       {"simulate", "bad.json", "--csv", "/dev/null"},
       "felis: error: /dev/null: cannot write: is a character device; felis writes only regular "
       "files"},
      {"output-is-input",
       good_file(),
       {"simulate", "bad.json", "--csv", "bad.json"},
       "felis: error: bad.json: cannot write: is this command's input; choose another name"},
      {"output-is-input-by-another-name",
       [](const fs::path& folder) {
         write_bytes(folder / "bad.png", preset_text());
         fs::create_directory(folder / "sub");
       },
       {"render", "bad.png", "-o", "sub/../bad.png", "--backend", "headless"},
       "felis: error: sub/../bad.png: cannot write: is this command's input; choose another name"},
      {"frames-into-a-foreign-folder",
       [](const fs::path& folder) {
         write_bytes(folder / "bad.json", preset_text());
         fs::create_directory(folder / "frames");
         write_bytes(folder / "frames" / "notes.txt", "mine");
       },
       {"render", "bad.json", "--animate", "-o", "frames", "--backend", "headless"},
       "felis: error: frames: cannot write frames: the folder holds \"notes.txt\", which is not a "
       "frame of an earlier run; give an empty or new folder"},
      {"input-is-device",
       [](const fs::path&) {},
       {"validate", "/dev/zero"},
       "felis: error: /dev/zero: cannot read: is a character device, not a session"},
      {"input-too-large",
       [](const fs::path& folder) {
         { std::ofstream(folder / "bad.json"); }
         fs::resize_file(folder / "bad.json", std::size_t{65} << 20);  // sparse: no disk used
       },
       {"validate", "bad.json"},
       "felis: error: bad.json: cannot read: 65 MiB is larger than 64 MiB, the most a session "
       "may hold"},
      // [SECTION] round two: second adversarial pass
      {"study-output-is-the-session",
       [](const fs::path& folder) { write_bytes(folder / "seeds.png", preset_text()); },
       {"study", "seeds", "seeds.png", "--seeds", "1..2", "--iterations", "1", "--out", "."},
       "felis: error: ./seeds.png: cannot write: is this command's input; choose another name"},
      {"study-jobs-over-the-session",
       [](const fs::path& folder) { write_bytes(folder / "bad.json", preset_text()); },
       {"study", "seeds", "bad.json", "--seeds", "1..2", "--emit-jobs", "bad.json"},
       "felis: error: bad.json: cannot write: is this command's input; choose another name"},
      // [SECTION] round two: sessions inside PNGs (issue 12)
      {"png-without-session",
       png_file(felis::test::tiny_png()),
       {"validate", "bad.png"},
       "felis: error: bad.png: this PNG carries no Felis session (felis render, the workbench's "
       "snapshots and study plots write one, in an iTXt chunk \"felis-session\")"},
      {"png-truncated",
       png_file(felis::test::png_with_session(preset_text()).substr(0, 33 + 40)),
       {"validate", "bad.png"},
       "felis: error: bad.png: cannot read: the PNG is truncated (it ends inside its iTXt chunk "
       "at byte 33)"},
      {"png-damaged",
       png_file(flipped(felis::test::png_with_session(preset_text()), 33 + 8 + 30)),
       {"simulate", "bad.png"},
       "felis: error: bad.png: cannot read: the PNG is damaged (its iTXt chunk at byte 33 fails "
       "its CRC check)"},
      {"png-session-zip-bomb",
       [](const fs::path& folder) {
         write_bytes(folder / "bad.png",
                     felis::test::tiny_png(felis::test::png_chunk(
                         "iTXt", felis::test::itxt_data("felis-session",
                                                        felis::test::zlib_spaces(256)))));
       },
       {"validate", "bad.png"},
       "felis: error: bad.png: cannot read: the PNG's \"felis-session\" chunk holds more than 64 "
       "MiB, the most a session may hold"},
      {"png-session-not-zlib",
       png_file(felis::test::tiny_png(felis::test::png_chunk(
           "iTXt", felis::test::itxt_data("felis-session", "{\"format\": \"felis-session\"}")))),
       {"validate", "bad.png"},
       "felis: error: bad.png: cannot read: the PNG's \"felis-session\" chunk is damaged (its "
       "compressed text: incorrect header check)"},
      {"png-two-sessions",
       [](const fs::path& folder) {
         const std::string chunk = felis::test::png_chunk(
             "iTXt", felis::test::itxt_data("felis-session",
                                            felis::test::zlib_compressed(preset_text())));
         write_bytes(folder / "bad.png", felis::test::tiny_png(chunk + chunk));
       },
       {"validate", "bad.png"},
       "felis: error: bad.png: cannot read: the PNG holds 2 \"felis-session\" chunks: which one "
       "is its session is not clear"},
      {"png-invalid-json",
       png_file(felis::test::png_with_session("{\"format\": \"felis-session\",\n \"version\": 1,,\n}\n")),
       {"validate", "bad.png"},
       "felis: error: bad.png: invalid JSON at line 2, column 15: syntax error while parsing "
       "object key - unexpected ','; expected string literal"},
      {"png-invalid-session",
       png_file(felis::test::png_with_session(edited([](Json& d) { d["model"]["I1"] = "heavy"; }))),
       {"render", "bad.png", "-o", "out.png", "--backend", "headless"},
       "felis: error: bad.png: /model/I1: expected a number in (0, 1000000], got \"heavy\""},
      {"optimize-over-its-png",
       png_file(felis::test::png_with_session(preset_text())),
       {"optimize", "bad.png", "--iterations", "1"},
       "felis: error: bad.png: cannot write: is a PNG picture, and a session is written as JSON: "
       "write it to another file (NAME.json)"},
      {"optimize-output-is-a-png",
       [](const fs::path& folder) {
         write_bytes(folder / "bad.json", preset_text());
         write_bytes(folder / "picture.png", felis::test::tiny_png());
       },
       {"optimize", "bad.json", "--iterations", "1", "-o", "picture.png"},
       "felis: error: picture.png: cannot write: is a PNG picture, and a session is written as "
       "JSON: write it to another file (NAME.json)"},
#if FELIS_HAS_GUI
      {"gui-png-without-session",
       [](const fs::path& folder) {
         write_bytes(folder / "bad.png", felis::test::tiny_png());
         write_bytes(folder / "s.json", R"([{"frames": 1}])");
       },
       {"gui", "bad.png", "--headless", "--script", "s.json", "--out", "out"},
       "felis: error: bad.png: this PNG carries no Felis session (felis render, the workbench's "
       "snapshots and study plots write one, in an iTXt chunk \"felis-session\")"},
      {"serve-bind-name",
       [](const fs::path&) {},
       {"serve", "--bind", "example.com"},
       "felis: error: --bind: \"example.com\" is not an IP address (e.g. 127.0.0.1 or ::1)"},
      {"serve-root-missing",
       [](const fs::path&) {},
       {"serve", "--root", "nowhere"},
       "felis: error: --root: nowhere: No such file or directory"},
      {"serve-root-file",
       [](const fs::path& folder) { write_bytes(folder / "notes.txt", "x"); },
       {"serve", "--root", "notes.txt"},
       "felis: error: --root: notes.txt is not a folder"},
#endif
  };
  return table;
}

// Every file and folder below `root`: type, permissions and bytes.
std::map<std::string, std::string> snapshot(const fs::path& root) {
  std::map<std::string, std::string> entries;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    const fs::file_status status = entry.symlink_status();
    std::string description = std::to_string(static_cast<int>(status.type())) + " " +
                              std::to_string(static_cast<int>(status.permissions()));
    if (status.type() == fs::file_type::regular) {
      description += ' ';
      description += read_bytes(entry.path());  // not " " + …: GCC 12 warns falsely (-Wrestrict)
    }
    entries[fs::relative(entry.path(), root).string()] = description;
  }
  return entries;
}

class BadInputTest : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadInputTest, OneMessageExitTwoNothingWritten) {
  const BadInput& c = GetParam();
  std::string folder_template = (fs::temp_directory_path() / "felis-bad-XXXXXX").string();
  ASSERT_NE(::mkdtemp(folder_template.data()), nullptr);
  const fs::path folder = folder_template;
  // Writable by the unprivileged user too, so "nothing written" is felis's choice, not a denial.
  fs::permissions(folder, fs::perms::all);
  if (c.unprivileged && !felis::reliability::can_drop_privileges(folder, FELIS_BINARY)) {
    fs::remove_all(folder);
    GTEST_SKIP() << c.name
                 << ": needs to run felis as an unprivileged user (root ignores permissions), and "
                    "this process cannot setuid or that user cannot reach "
                 << FELIS_BINARY;
  }
  c.setup(folder);
  const auto before = snapshot(folder);
  const auto outcome = felis::reliability::run_program(FELIS_BINARY, c.args, folder, c.unprivileged,
                                                       std::chrono::seconds(60));
  const auto after = snapshot(folder);
  fs::permissions(folder, fs::perms::all);
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    if (entry.is_directory()) fs::permissions(entry.path(), fs::perms::all);
  }
  fs::remove_all(folder);

  // In the test report (--gtest_output=json): what felis answered, for the table.
  RecordProperty("stderr", outcome.err);
  RecordProperty("exit_code", outcome.exit_code);
  EXPECT_FALSE(outcome.timed_out) << "felis hung";
  EXPECT_EQ(outcome.signal, 0) << "felis died of signal " << outcome.signal;
  EXPECT_EQ(outcome.exit_code, 2);
  EXPECT_EQ(outcome.err, c.message + "\n");
  EXPECT_EQ(outcome.out, "");
  EXPECT_EQ(after, before) << "felis wrote or changed something in the folder";
}

INSTANTIATE_TEST_SUITE_P(Rows, BadInputTest, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<BadInput>& param_info) {
                           std::string name = param_info.param.name;
                           for (char& ch : name) {
                             if (ch == '-') ch = '_';
                           }
                           return name;
                         });

// docs/bad-input.md has a row for every case here, with the message felis prints.
TEST(BadInputTable, DocumentsEveryRowWithItsMessage) {
  const std::string doc = read_bytes(kSourceDir / "docs" / "bad-input.md");
  ASSERT_FALSE(doc.empty());
  for (const BadInput& c : cases()) {
    const std::size_t row = doc.find("| `" + c.name + "` |");
    ASSERT_NE(row, std::string::npos) << "docs/bad-input.md has no row `" << c.name << "`";
    const std::string line = doc.substr(row, doc.find('\n', row) - row);
    std::string escaped;
    for (char ch : c.message) escaped += ch == '|' ? std::string("\\|") : std::string(1, ch);
    EXPECT_NE(line.find(escaped), std::string::npos)
        << "the row `" << c.name << "` does not show the message:\n"
        << c.message;
  }
}

}  // namespace
