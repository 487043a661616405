// Which instruction set the pair and ball kernels run on (engine.hpp).
#include <stdexcept>
#include <string>

#include "core/lanes_avx.hpp"
#include "engine/engine.hpp"

namespace crumble {

namespace {

InstructionSet instruction_set_in_use = cpu_has_avx512vl() ? InstructionSet::avx512 : cpu_has_avx() ? InstructionSet::avx : InstructionSet::sse2;

}  // namespace

InstructionSet instruction_set() { return instruction_set_in_use; }

bool cpu_runs(InstructionSet k) {
  return k == InstructionSet::sse2 || (k == InstructionSet::avx && cpu_has_avx()) || (k == InstructionSet::avx512 && cpu_has_avx512vl());
}

const char* instruction_set_name(InstructionSet k) {
  return k == InstructionSet::avx512 ? "avx512" : k == InstructionSet::avx ? "avx" : "sse2";
}

void set_instruction_set(InstructionSet k) {
  if (!cpu_runs(k))
    throw std::invalid_argument(std::string("kernels: ") + instruction_set_name(k) + " needs an instruction set this CPU does not report");
  instruction_set_in_use = k;
}

}  // namespace crumble
