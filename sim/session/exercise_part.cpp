#include "sim/session/exercise_part.hpp"

#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "sim/core/config.hpp"
#include "sim/core/paths.hpp"
#include "sim/session/exercise.hpp"
#include "sim/session/recording.hpp"
#include "sim/session/session.hpp"

namespace cabsim::session {

namespace {
class ExercisePart final : public SessionPart {
public:
  void add_options(CLI::App& run, CLI::App&) override {
    run.add_option("--exercise", file_, "Exercise file (content/exercises/*.toml): its scenario, events and scoring");
  }

  void prepare(SessionOptions& options, const SessionRequest& request) override {
    if (request.replay() || file_.empty()) return;
    document_ = read_toml_file(resolve_content_path(file_));
    options.scenario_file = load_exercise_def(*document_).scenario_file;
  }

  void attach(Session& s, const SessionRequest& request, SessionOffers&) override {
    if (request.replay()) {
      const nlohmann::json& header = request.replaying->header;
      if (header.contains("exercise")) s.add_exercise(header["exercise"], &std::cout);  // re-scored from the recorded file
      return;
    }
    if (document_) s.add_exercise(document_json(*document_), &std::cout);
  }

  void finish(Session& s, const SessionRequest& request) override {
    const ExerciseComponent* exercise = s.exercise();
    if (request.replay() || !exercise) return;
    std::cout << "cabsim: exercise: score " << exercise->score() << (exercise->passed() ? ", passed" : ", not passed") << "\n";
  }

  // A scenario chosen in the console runs on its own, without the exercise; an exercise chosen
  // there (already validated by the console) scores the next session.
  void restart(const NextSession& next) override {
    if (next.exercise) document_ = read_toml_file(*next.exercise);
    else if (next.scenario) document_.reset();
  }

private:
  std::string file_;
  std::optional<TomlDocument> document_;
};
}  // namespace

std::unique_ptr<SessionPart> make_exercise_part() { return std::make_unique<ExercisePart>(); }

}  // namespace cabsim::session
