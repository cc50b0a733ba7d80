#pragma once
// The DIS entity type (SISO-REF-010, "Entity Types") of each shipped vehicle kind, and back.
#include <string>

#include "dis/pdu.hpp"

namespace cabsim::dis {

// A kind not in the table is a land platform of no particular country or category (1.1.0.0.0):
// a receiver still draws a vehicle on the ground.
EntityType entity_type_of(const std::string& vehicle_kind);
// The shipped kind whose type matches kind, domain, country, category and subcategory ("" none).
std::string vehicle_kind_of(const EntityType& type);

}  // namespace cabsim::dis
