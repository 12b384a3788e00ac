#include "mission/mission_result.hpp"

namespace mission {

const char* toString(MissionPhase phase) {
  switch (phase) {
    case MissionPhase::TakeOff:
      return "take-off";
    case MissionPhase::InitialScan:
      return "initial scan";
    case MissionPhase::Plan:
      return "plan";
    case MissionPhase::Fly:
      return "fly";
    case MissionPhase::ReturnHome:
      return "return home";
    case MissionPhase::Land:
      return "land";
    case MissionPhase::BatterySwap:
      return "battery swap";
    case MissionPhase::Done:
      return "done";
  }
  return "?";
}

}  // namespace mission
