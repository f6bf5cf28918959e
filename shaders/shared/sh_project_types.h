// shaders/shared/sh_project_types.h: the SH projection of light probes on the GPU (compute/sh_project_*.comp)
// and on the CPU (src/math/sh_projection.cpp) share these sizes and this indexing.
// Lat-long probes are projected separably, in the probe's own frame (polar axis = the scene's +y): per row,
// the azimuthal terms F_k = sum over columns of cos/sin(m f_column) * L(texel), k indexing cos(m f) for
// m = 0..B-1 and then sin(m f) for m = 1..B-1 (2B-1 terms), f the column's centre azimuth; then
// L'_lm = sum over rows of R_lm(row) * F_k(m)(row), where R (computed on the CPU, sh_projection.cpp) holds the
// exact texel integrals: the polar integral over the row times the column-width factor of the azimuthal one. The probe reaches the GPU as an
// RGBA32F uniform texel buffer (one fetch per texel; on lavapipe much faster than storage-buffer loads).
#ifndef PRT_SH_PROJECT_TYPES_H
#define PRT_SH_PROJECT_TYPES_H
#include "shared/prelude.h"
#include "shared/sh_basis.h"

#define SH_PROJECT_ROW_THREADS 8      // threads per row in sh_project_rows.comp: one lavapipe subgroup, the fastest there (8 to 64 measured)
#define SH_PROJECT_COMBINE_THREADS 64 // threads per coefficient in sh_project_combine.comp
#define SH_PROJECT_TEXEL_THREADS 64   // threads per workgroup in sh_project_texels.comp
#define SH_PROJECT_MAX_TERMS (2 * SH_MAX_BANDS - 1)
// Bindings: the first pass reads the probe (0, a texel buffer) and writes partial sums (1); the second reads
// them (0) and an optional table (1), and writes the coefficients (2).

PRT_NAMESPACE_BEGIN

struct ShProjectParams {
    uint width;
    uint height;
    uint bands;
    uint texelsPerGroup; // sh_project_texels.comp: texels each workgroup reduces
};

// Azimuth f of the centre of lat-long column x (probe frame: f = -(u - 0.5) 2 pi).
PRT_FN float shLatLongColumnAzimuth(uint x, uint width) {
    return -((float(x) + 0.5f) / float(width) - 0.5f) * 6.28318530717958648f;
}

// Index of the azimuthal term of order m (cos for m >= 0, sin for m < 0) among the 2B-1 terms.
PRT_FN int shAzimuthTerm(int m, int bands) { return m >= 0 ? m : bands - 1 - m; }

PRT_NAMESPACE_END
#endif
