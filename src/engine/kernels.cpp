// The table of engine/kernels.hpp: one row of kernels per instruction set.
#include "engine/kernels.hpp"

namespace crumble {

const StepKernels& kernels_for(InstructionSet k) {
  using namespace kernels;
  static const StepKernels sse2{contact_pass2, bond_pass2, integrate_balls2};
  static const StepKernels avx{contact_pass4, bond_pass4, integrate_balls4};
  static const StepKernels avx512{contact_pass8, bond_pass8, integrate_balls8};
  return k == InstructionSet::avx512 ? avx512 : k == InstructionSet::avx ? avx : sse2;
}

}  // namespace crumble
