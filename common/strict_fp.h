// Pins the floating-point semantics the format's reconstruction needs (spec section 1:
// binary64, every operation rounded separately, no fused multiply-add, no excess
// precision), whatever flags the sources are built with: a vendor compiling format/
// and common/ with -O3 -march=native -std=gnu++20 (GNU modes contract a*b+c into FMA)
// decoded 19 of 27 golden levels differently before this header (issue 12).
//
// Every decoder source starts with this include and NMSH_STRICT_FP_BEGIN: from there
// to the end of the translation unit contraction is off. Headers with inline
// arithmetic (common/vec3.h) bracket it with NMSH_STRICT_FP_BEGIN / NMSH_STRICT_FP_END
// so that they do not change the code of whoever includes them.
#pragma once
#include <cfloat>

#if defined(__FAST_MATH__)
#error "nmsh: -ffast-math (or -Ofast) breaks the normative decoder arithmetic; build format/ and common/ without it"
#endif
#if !defined(FLT_EVAL_METHOD) || FLT_EVAL_METHOD != 0
#if !(defined(__i386__) && defined(__SSE2_MATH__))
#error "nmsh: double arithmetic must be evaluated in double (FLT_EVAL_METHOD == 0); on 32-bit x86 use -msse2 -mfpmath=sse"
#endif
#endif

#if defined(__clang__)
#define NMSH_STRICT_FP_BEGIN _Pragma("float_control(push)") _Pragma("STDC FP_CONTRACT OFF") _Pragma("clang fp contract(off)")
#define NMSH_STRICT_FP_END _Pragma("float_control(pop)")
#elif defined(__GNUC__)
// GCC ignores the STDC pragma in C++; its optimize pragma sets the same option per function.
#define NMSH_STRICT_FP_BEGIN _Pragma("GCC push_options") _Pragma("GCC optimize(\"fp-contract=off\")")
#define NMSH_STRICT_FP_END _Pragma("GCC pop_options")
#elif defined(_MSC_VER)
#define NMSH_STRICT_FP_BEGIN __pragma(float_control(precise, on, push)) __pragma(fp_contract(off))
#define NMSH_STRICT_FP_END __pragma(float_control(pop))
#else
#define NMSH_STRICT_FP_BEGIN _Pragma("STDC FP_CONTRACT OFF")
#define NMSH_STRICT_FP_END
#endif
