//! The scene's smoothing kernel as a value: one place turns (kind, h) into a kernel, with
//! static dispatch so every neighbour loop is compiled once per kernel (no virtual call in a
//! pair loop). The kernels themselves are in `terrasph-core/src/kernel.rs` (cubic spline:
//! Bui et al. 2007, Eq. 5; Wendland C2).

/// Runs `$body` with `$k` bound to the kernel of kind `$kind` (a `terrasph_core::KernelKind`)
/// for smoothing length `$h` \[m\] in `$dim` dimensions: `with_kernel!(config.kernel, config.h,
/// V::DIM, |k| pass(&cache, k))`. The body is monomorphised for each kernel.
macro_rules! with_kernel {
    ($kind:expr, $h:expr, $dim:expr, |$k:ident| $body:expr) => {
        match $kind {
            terrasph_core::KernelKind::CubicSpline => {
                let $k = <terrasph_core::CubicSpline as terrasph_core::Kernel>::new($h, $dim);
                $body
            }
            terrasph_core::KernelKind::WendlandC2 => {
                let $k = <terrasph_core::WendlandC2 as terrasph_core::Kernel>::new($h, $dim);
                $body
            }
        }
    };
}

pub(crate) use with_kernel;
