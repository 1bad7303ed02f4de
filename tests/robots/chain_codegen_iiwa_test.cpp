// The 7-joint arm's generated closed form (fj-chain-codegen) against SerialChain: M, C q', g and
// C q' + g to 1e-12 relative, M positive definite, at seeded random states. In the closed_loop
// tier (release): its header costs 47 s of compile under ASan -Og, 1.6 s at -O2 (measured, g++).
#include "chain_codegen_check.hpp"
#include "fj/robots/lbr_iiwa14.hpp"
#include "fj/robots/lbr_iiwa14_closed_form.hpp"

namespace fj {
namespace {

TEST(ChainCodegen, Iiwa14EqualsSerialChain) {
  test::expect_closed_form_equals_chain<robots::lbr_iiwa14_closed_form>(robots::lbr_iiwa14<double>(), 200);
}

}  // namespace
}  // namespace fj
