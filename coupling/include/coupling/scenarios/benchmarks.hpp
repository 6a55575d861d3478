#pragma once
// The benchmarks behind `lbmix bench`: the libraries' own (fluid kernel against the memory
// bandwidth, IB transfer rates, hard-sphere events), reached through libcoupling so that apps/
// depends on coupling alone (design.md dependency rule).
#include "ibm/benchmark.hpp"
#include "lbm/benchmark.hpp"
#include "particles/benchmark.hpp"
