// HLS pragmas and loop labels, seen by the HLS tool only. GCC and Clang warn (-Wall) about
// pragmas they do not know and labels that no goto uses, and the kernels must build with
// -Wall -Wextra -Werror; Vitis HLS defines __SYNTHESIS__ while it synthesises, so there each
// macro becomes the pragma (_Pragma) or the label it stands for, beside the loop it shapes.
#ifndef CARMEN_HLS_PRAGMA_H_
#define CARMEN_HLS_PRAGMA_H_

#ifdef __SYNTHESIS__
#define CARMEN_HLS_PRAGMA(x) _Pragma(#x)
#define CARMEN_HLS_LOOP(name) name:
#else
#define CARMEN_HLS_PRAGMA(x)
#define CARMEN_HLS_LOOP(name)
#endif

#endif  // CARMEN_HLS_PRAGMA_H_
