#pragma once
// The indicator flasher relay: while an indicator switch is on, its lamp is lit for the first
// half of each period, counted from the moment the first switch went on (a relay starts lit; the
// hazard lights' two sides flash together). 1.5 Hz: UN ECE R48 and SAE J590 ask for 60 to 120
// flashes a minute, 90 being usual. On simulation time, so a run and its replay flash alike and
// every reader — the cab's $CABOUT lamps, OutGauge, the overlay — sees the same lamp.
namespace cabsim::vehicle {

class IndicatorFlasher {
public:
  static constexpr double kFrequencyHz = 1.5;
  struct Lamps {
    bool left = false, right = false;
  };
  // The switches' state at simulation time `time_s` (non-decreasing); returns the lit lamps.
  Lamps update(bool left_on, bool right_on, double time_s);

private:
  bool running_ = false;
  double since_s_ = 0.0;
};

}  // namespace cabsim::vehicle
