// Network tests run once per way of feeding the point branch's global feature to the heads.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "host/fusion_heads.h"

namespace pvn3d::test {

inline auto both_global_features() {
  return ::testing::Values(GlobalFeature::kFoldIntoHeads, GlobalFeature::kBroadcast);
}

inline std::string global_feature_name(const ::testing::TestParamInfo<GlobalFeature>& info) {
  return info.param == GlobalFeature::kBroadcast ? "broadcast" : "folded";
}

}  // namespace pvn3d::test
