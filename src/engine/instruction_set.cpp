// Which instruction set the pair and ball kernels run on (engine.hpp).
#include <stdexcept>
#include <string>

#include "lanes/lane4.hpp"
#include "engine/engine.hpp"

namespace crumble {

InstructionSet fastest_instruction_set() {
  return cpu_has_avx512vl() ? InstructionSet::avx512
         : cpu_has_avx()    ? InstructionSet::avx
                            : InstructionSet::sse2;
}

bool cpu_runs(InstructionSet k) {
  return k == InstructionSet::sse2 || (k == InstructionSet::avx && cpu_has_avx()) ||
         (k == InstructionSet::avx512 && cpu_has_avx512vl());
}

const char* instruction_set_name(InstructionSet k) {
  return k == InstructionSet::avx512 ? "avx512" : k == InstructionSet::avx ? "avx" : "sse2";
}

void use_instruction_set(Simulation& sim, InstructionSet k) {
  if (!cpu_runs(k)) {
    throw std::invalid_argument(std::string("instruction set ") + instruction_set_name(k) +
                                ": this CPU does not report it");
  }
  sim.instruction_set = k;
}

}  // namespace crumble
