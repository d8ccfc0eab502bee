// --emit-jobs and `felis study collect`: a study's points written as sessions with one `felis
// optimize` command each, and the finished jobs read back into the study's CSV and plot
// (study.hpp).
#include <algorithm>
#include <map>
#include <memory>
#include <sstream>
#include <system_error>
#include <utility>

#include "commands/study/study.hpp"
#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"

namespace felis::app::study {

namespace {

// A word for sh: in single quotes, each ' as '\\''.
std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// `missing` is said when the file cannot be read, `hint` after a parse error.
Json read_json_file(const std::filesystem::path& path, const std::string& missing,
                    const std::string& hint = {}) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw SessionError(path.string(), "", "cannot read: " + missing);
  }
  const std::string text = io::read_file(path, io::kMaxSessionBytes, "a study file").text;
  // Read as every Felis file is read: line and column, depth, duplicate keys, out-of-range numbers.
  try {
    return parse_json(text, path.string());
  } catch (const SessionError& e) {
    if (hint.empty()) throw;
    throw SessionError(e.source(), e.path(), e.message() + " (" + hint + ")");
  }
}

// A file named by study.json: a name inside DIR, as --emit-jobs writes them.
std::filesystem::path job_file(const std::filesystem::path& dir, const Json& name,
                               const std::string& where, const std::string& path) {
  const std::string text = name.get<std::string>();
  const std::filesystem::path relative(text);
  if (text.empty() || relative.is_absolute() ||
      std::any_of(relative.begin(), relative.end(),
                  [](const auto& part) { return part == ".."; })) {
    throw SessionError(where, path,
                       "expected a file name inside the folder, got \"" + shortened(text) + "\"");
  }
  return dir / relative;
}

std::vector<CollectedPoint> collect_points(const std::filesystem::path& dir, const Json& manifest) {
  const std::string where = (dir / "study.json").string();
  if (!manifest.contains("points") || !manifest["points"].is_array()) {
    throw SessionError(where, "/points", "expected an array of points");
  }
  std::vector<CollectedPoint> points;
  // Each file and each point (its session without the result) once: a point listed twice would
  // count twice in the statistics.
  std::map<std::string, std::string> files;
  std::map<std::string, std::size_t> settings;
  for (std::size_t i = 0; i < manifest["points"].size(); ++i) {
    const Json& p = manifest["points"][i];
    const std::string path = format("/points/%zu", i);
    if (!p.is_object() || !p.contains("output") || !p["output"].is_string() ||
        !p.contains("result") || !p["result"].is_string()) {
      throw SessionError(where, path, "expected {\"output\": file, \"result\": file}");
    }
    const std::filesystem::path output = job_file(dir, p["output"], where, path + "/output");
    const std::filesystem::path result = job_file(dir, p["result"], where, path + "/result");
    for (const auto& [key, file] : {std::pair{"/output", output}, std::pair{"/result", result}}) {
      const std::string name = file.lexically_normal().string();
      const auto [at, fresh] = files.emplace(name, path + key);
      if (!fresh) {
        throw SessionError(where, path + key,
                           "\"" + shortened(p[key + 1].get<std::string>()) +
                               "\" is already named at " + at->second);
      }
    }
    CollectedPoint point;
    point.session = load_session(output);
    if (!point.session.result) throw SessionError(output.string(), "/result", "no result");
    point.state = method_state(point.session, output.string());
    if (point.state.empty()) throw SessionError(output.string(), "/result", "no run state");
    Session without_result = point.session;
    without_result.result.reset();
    const auto [same, fresh] = settings.emplace(dump_session(without_result), i);
    if (!fresh) {
      throw SessionError(where, path,
                         format("the same point as /points/%zu (its session differs only in its "
                                "result)",
                                same->second));
    }
    const Json summary = read_json_file(result, "has its job run?", "did its job fail?");
    if (!summary.is_object()) {
      throw SessionError(result.string(), "", "expected the --json summary of optimize");
    }
    // The summary is the run's: J as its session holds it, a time >= 0.
    if (!summary.contains("J") || !summary["J"].is_number()) {
      throw SessionError(result.string(), "/J",
                         "expected a number (the --json summary of optimize), got " +
                             (summary.contains("J") ? shortened(summary["J"].dump()) : "nothing"));
    }
    // The session's J is made again when it loads (refresh_result): a job run by another build
    // of felis may differ from it by round-off, and by no more.
    if (!agrees_to_round_off(summary["J"].get<double>(), point.session.result->cost)) {
      throw SessionError(result.string(), "/J",
                         "expected the J of " + output.filename().string() + " (" +
                             format_value(point.session.result->cost) + "), got " +
                             shortened(summary["J"].dump()));
    }
    if (!summary.contains("seconds") || !summary["seconds"].is_number() ||
        !(summary["seconds"].get<double>() >= 0.0)) {
      throw SessionError(result.string(), "/seconds",
                         "expected a number >= 0 (the --json summary of optimize)");
    }
    point.seconds = summary["seconds"].get<double>();
    points.push_back(std::move(point));
  }
  return points;
}

struct CollectOptions {
  std::string dir;
  std::string out_dir;
  int threads = 0;
};

// `felis study collect DIR`: the results of the jobs --emit-jobs wrote, as the study's CSV and
// plot.
void run_collect(const CollectOptions& options, Context& context) {
  const std::filesystem::path dir = options.dir;
  const std::string where = (dir / "study.json").string();
  Json manifest = read_json_file(dir / "study.json",
                                 "DIR should be the FILE.d folder that --emit-jobs FILE wrote");
  if (!manifest.is_object() || !manifest.contains("study") || !manifest["study"].is_string() ||
      (manifest["study"] != "seeds" && manifest["study"] != "penalty" &&
       manifest["study"] != "duration")) {
    throw SessionError(where, "/study", "expected \"seeds\", \"penalty\" or \"duration\"");
  }
  const std::string study = manifest["study"].get<std::string>();
  CollectedStudy collected;
  collected.where = where;
  collected.base = load_session(dir / "base.json");
  collected.points = collect_points(dir, manifest);
  if (collected.points.empty()) throw SessionError(where, "/points", "no points");
  collected.out_dir = options.out_dir.empty() ? dir.string() : options.out_dir;
  collected.source = "collect " + dir.string();
  collected.threads = options.threads;
  // Every file collect read: a study.json naming an output seeds.csv had it replaced by the CSV.
  collected.inputs = inputs_of({dir / "study.json", dir / "base.json"});
  for (std::size_t i = 0; i < manifest["points"].size(); ++i) {
    const std::string path = format("/points/%zu", i);
    for (const char* key : {"output", "result"}) {
      const auto id =
          io::file_id(job_file(dir, manifest["points"][i][key], where, path + "/" + key));
      if (id) collected.inputs.push_back(*id);
    }
  }
  collected.manifest = std::move(manifest);
  check_figure_writer();
  if (study == "seeds") {
    collect_seeds(collected, context);
  } else if (study == "penalty") {
    collect_penalty(collected, context);
  } else {
    collect_duration(collected, context);
  }
}

}  // namespace

void emit_jobs(const std::string& jobs_file, const std::string& study, const Session& base,
               const std::vector<Session>& points, Json extra, const io::Inputs& inputs,
               Context& context) {
  namespace fs = std::filesystem;
  // Before anything is made: --emit-jobs naming the session replaced it by the job list.
  check_writable(jobs_file, inputs);
  const fs::path file = fs::absolute(jobs_file);
  const fs::path dir = file.string() + ".d";
  // One command a line: a path with a line break (or another control character) would split one.
  const std::string name = file.string();
  if (std::any_of(name.begin(), name.end(),
                  [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; })) {
    throw SessionError("", "--emit-jobs",
                       "the job file's path may not hold control characters (line breaks, tabs): "
                       "the job list has one command a line");
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    throw SessionError("", "--emit-jobs", "cannot create " + dir.string() + ": " + ec.message());
  }
  check_writable(file, inputs);
  const fs::path felis = fs::read_symlink("/proc/self/exe", ec);
  const std::string program = ec ? std::string("felis") : felis.string();
  save_session_atomic(base, dir / "base.json", inputs);
  Json manifest = Json::object();
  manifest["study"] = study;
  for (auto& [key, value] : extra.items()) manifest[key] = value;
  Json list = Json::array();
  std::ostringstream jobs;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::string stem = format("point-%04zu", i);
    save_session_atomic(points[i], dir / (stem + ".json"), inputs);
    list.push_back({{"session", stem + ".json"},
                    {"output", stem + ".out.json"},
                    {"result", stem + ".result.json"}});
    jobs << shell_quote(program) << " optimize " << shell_quote((dir / (stem + ".json")).string())
         << " --iterations " << points[i].optimizer.iterations << " --threads 1 -o "
         << shell_quote((dir / (stem + ".out.json")).string()) << " --json > "
         << shell_quote((dir / (stem + ".result.json")).string()) << " 2> "
         << shell_quote((dir / (stem + ".log")).string()) << '\n';
  }
  manifest["points"] = list;
  io::write_file(dir / "study.json", manifest.dump(2) + "\n");
  io::write_file(file, jobs.str());
  std::ostream& out = *context.out;
  out << format("study %s: %zu jobs, one `felis optimize` each\n", study.c_str(), points.size());
  out << "wrote " << file.string() << " and " << dir.string() << "/\n";
  out << "run them, e.g.: parallel < " << file.string() << "\nthen: felis study collect "
      << dir.string() << '\n';
}

void add_collect_command(CLI::App& study, Context& context) {
  auto options = std::make_shared<CollectOptions>();
  CLI::App* collect = study.add_subcommand(
      "collect", "Gather the results of the jobs --emit-jobs wrote into the study's CSV and plot");
  collect->add_option("DIR", options->dir, "The FILE.d folder --emit-jobs FILE wrote")->required();
  collect->add_option("--out", options->out_dir, "Folder for the CSV and the plot (default: DIR)");
  collect
      ->add_option("--threads", options->threads,
                   "Threads for the final SLSQP of duration points (0: all cores)")
      ->check(CLI::Range(0, 1024));
  collect->callback([options, &context] { run_collect(*options, context); });
}

}  // namespace felis::app::study
