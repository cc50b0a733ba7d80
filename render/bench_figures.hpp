#pragma once
// The render room's figure in `cabsim bench` (CONTRACT): wall time of one frame of the cab's
// channels at 640x360 on the given terrain, in milliseconds; nullopt without a GL context.
#include <optional>

namespace cabsim::terrain {
class Terrain;
}

namespace cabsim::render {
std::optional<double> render_frame_ms(const terrain::Terrain& terrain);
}
