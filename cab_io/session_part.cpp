#include "cab_io/session_part.hpp"

#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "cab_io/cab_input_source.hpp"
#include "cab_io/cab_link.hpp"
#include "cab_io/cab_output_component.hpp"
#include "cab_io/controller_feedback.hpp"
#include "cab_io/controller_input_source.hpp"
#include "cab_io/input_calibration.hpp"
#include "cab_io/link_transport.hpp"
#include "sim/core/paths.hpp"
#include "sim/session/session.hpp"

namespace cabsim::cab {

namespace {
class CabPart final : public session::SessionPart {
public:
  void add_options(CLI::App& run, CLI::App&) override {
    auto* cab_opt = run.add_option("--cab-input", cab_input_, "Cab link: udp:HOST:PORT or serial:DEVICE[@BAUD]");
    run.add_option("--controller", controller_, "Desk game controller / wheel and keyboard (SDL2), mapped by this file")
        ->expected(0, 1)->default_str("calibration/controllers.toml")->excludes(cab_opt);
  }

  void attach(session::Session& s, const session::SessionRequest& request, session::SessionOffers&) override {
    if (request.replay()) return;
    add_cab(s);
    add_controller(s, request.headless || !request.display);
  }

  // The links go with their session (a console's reset opens them again for the next).
  void finish(session::Session&, const session::SessionRequest&) override {
    cab_link_.reset();
    controller_link_.reset();
  }

private:
  void add_cab(session::Session& s) {
    if (cab_input_.empty()) return;
    const auto calibration = load_cab_input_calibration(resolve_content_path(kDefaultCabInputsFile));
    cab_link_ = std::make_unique<CabLink>(parse_link_uri(cab_input_));
    s.set_input_source(std::make_unique<CabInputSource>(*cab_link_, calibration), true);
    s.manager().add_component<CabOutputComponent>(s.signals(), *cab_link_);
    for (const char* name : {"cab/link_ok", "cab/lines_ok", "cab/lines_bad", "cab/seq_gaps"}) s.record_external(name);
  }

  // The desk setup, in the cab link's place (same safe state when the device goes), with force
  // feedback from the wheel torque.
  void add_controller(session::Session& s, bool headless) {
    if (controller_.empty()) return;
    const ControllerMapping mapping = load_controller_mapping(resolve_content_path(controller_));
    ControllerLinkDef link_def;
    link_def.allow_window = !headless;
    controller_link_ = std::make_unique<ControllerLink>(mapping, link_def);
    // Not the cab link (no cab/link_ok); its health is controller/connected and the session's safe state.
    s.set_input_source(std::make_unique<ControllerInputSource>(*controller_link_, mapping), false);
    s.manager().add_component<ControllerFeedbackComponent>(s.signals(), *controller_link_, mapping.feedback);
    for (const char* name : {"controller/connected", "controller/ffb_level"}) s.record_external(name);
  }

  std::string cab_input_;
  std::string controller_;  // mapping file, "" = none
  std::unique_ptr<CabLink> cab_link_;
  std::unique_ptr<ControllerLink> controller_link_;
};
}  // namespace

std::unique_ptr<session::SessionPart> make_session_part() { return std::make_unique<CabPart>(); }

}  // namespace cabsim::cab
