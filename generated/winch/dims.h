/* Sizes of the generated model; written by cranesim.modelgen.build. */
#ifndef CRANESIM_DIMS_H
#define CRANESIM_DIMS_H
#define CRANESIM_MODEL_NAME "winch"
#define NX 3
#define NU 7
#define NP 22
#define NM 1
#define NY 19
#define NZ 4
#define NR 2
#define ODE_SZ_W 23
#define ODE_SZ_IW 0
#define OUT_SZ_W 24
#define OUT_SZ_IW 0
#define GUARDS_SZ_W 6
#define GUARDS_SZ_IW 0
#define INIT_SZ_W 9
#define INIT_SZ_IW 0
#define JAC_SZ_W 45
#define JAC_SZ_IW 0
#define RESET_SZ_W 7
#define RESET_SZ_IW 0
#define JAC_NNZ 7
#endif
