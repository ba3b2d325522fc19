// The fused contact laws (kernel_effect.h): the common compositions, evaluated in one call. A pair
// law whose contact effects are exactly one of these lists, in evaluation order, uses it; the
// results are the same bits as calling the effects one by one (tests/test_effects.cpp).
#include "../kernel_effect.h"
#include "hertz.h"
#include "mindlin.h"
#include "rolling_cdt.h"

namespace dibble::models {
namespace {

const FusionRegistrar<HertzKernel, MindlinKernel, CdtKernel> hertz_mindlin_cdt({"hertz", "mindlin", "cdt"});
const FusionRegistrar<HertzKernel, MindlinKernel> hertz_mindlin({"hertz", "mindlin"});

}  // namespace
}  // namespace dibble::models
