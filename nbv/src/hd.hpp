#pragma once
// NBV_HD marks functions compiled for both the CPU backend and the CUDA kernels, so the
// per-particle physics is written once (DESIGN.md: one algorithm, two backends).
#if defined(__CUDACC__)
#define NBV_HD __host__ __device__ __forceinline__
#else
#define NBV_HD inline
#endif
