// The stage registry: every entry of net/stages/list.h.

#include "net/stages/stage_kit.h"

namespace waggle::net {

#define WAGGLE_STAGE(id) extern const StageEntry kStage_##id;
#include "net/stages/list.h"
#undef WAGGLE_STAGE

const std::vector<const StageEntry*>& stage_registry() {
  static const std::vector<const StageEntry*> entries = {
#define WAGGLE_STAGE(id) &kStage_##id,
#include "net/stages/list.h"
#undef WAGGLE_STAGE
  };
  return entries;
}

const StageEntry* find_stage(std::string_view name) {
  for (const StageEntry* e : stage_registry()) {
    if (e->name == name) return e;
  }
  return nullptr;
}

const std::vector<StageInfo>& known_stages() {
  static const std::vector<StageInfo> info = [] {
    std::vector<StageInfo> out;
    for (const StageEntry* e : stage_registry()) out.push_back(StageInfo{e->name, e->synopsis});
    return out;
  }();
  return info;
}

}  // namespace waggle::net
