/* Sizes of the generated model; written by cranesim.modelgen.build. */
#ifndef CRANESIM_DIMS_H
#define CRANESIM_DIMS_H
#define CRANESIM_MODEL_NAME "crane"
#define NX 6
#define NU 24
#define NP 50
#define NM 0
#define NY 26
#define NZ 0
#define NR 0
#define ODE_SZ_W 75
#define ODE_SZ_IW 0
#define OUT_SZ_W 201
#define OUT_SZ_IW 0
#define GUARDS_SZ_W 0
#define GUARDS_SZ_IW 0
#define INIT_SZ_W 1
#define INIT_SZ_IW 0
#define JAC_SZ_W 206
#define JAC_SZ_IW 0
#define RESET_SZ_W 1
#define RESET_SZ_IW 0
#define JAC_NNZ 21
#endif
