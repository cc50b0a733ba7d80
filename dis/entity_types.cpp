#include "dis/entity_types.hpp"

#include <array>

namespace cabsim::dis {

namespace {
struct KindType {
  const char* vehicle_kind;
  EntityType type;
};
// SISO-REF-010 (as generated into open-dis/opendis7-java, entities/<country>/platform/land):
// kind 1 platform, domain 1 land; countries 225 USA, 78 Germany.
//   light_utility_4x4 (HMMWV class): 1.1.225.6.1.1 Small Wheeled Utility Vehicle / HMMWV /
//     M998 Cargo/Troop Carrier (uid 10350, M998wMk19.java's specific);
//   truck_6x6 (FMTV M1083 class): 1.1.225.7.12 Large Wheeled Utility Vehicle / Stewart & Stevenson
//     Family of Medium Tactical Vehicles (uid 10481, M1079TruckVanLMTVwEquip.java's subcategory);
//   carrier_8x8 (LAV-25 class): 1.1.225.2.41.1 Armored Fighting Vehicle / LAV-25 8x8 / LAV-25
//     (uid 26362, LAV25.java);
//   passenger_car (Opel Zafira class, an MPV): 1.1.78.81.70 Car / Minivan (uid 25276,
//     deu/MercedesBenzVito.java's subcategory).
constexpr std::array<KindType, 4> kTypes = {{
    {"light_utility_4x4", {1, 1, 225, 6, 1, 1, 0}},
    {"truck_6x6", {1, 1, 225, 7, 12, 0, 0}},
    {"carrier_8x8", {1, 1, 225, 2, 41, 1, 0}},
    {"passenger_car", {1, 1, 78, 81, 70, 0, 0}},
}};
}  // namespace

EntityType entity_type_of(const std::string& vehicle_kind) {
  for (const KindType& k : kTypes)
    if (vehicle_kind == k.vehicle_kind) return k.type;
  return {1, 1, 0, 0, 0, 0, 0};
}

std::string vehicle_kind_of(const EntityType& t) {
  for (const KindType& k : kTypes) {
    const EntityType& m = k.type;
    if (t.kind == m.kind && t.domain == m.domain && t.country == m.country && t.category == m.category &&
        t.subcategory == m.subcategory)
      return k.vehicle_kind;
  }
  return "";
}

}  // namespace cabsim::dis
