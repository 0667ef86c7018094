//! Run-time AVX2 dispatch for the SCM's hot passes.
//!
//! [`with_avx2`] runs its closure inside a function compiled with AVX2 enabled, if the CPU
//! has AVX2 (three-operand instructions, fewer register copies and spills). AVX2 adds no
//! fused multiply–add, and Rust never contracts a multiply and an add, so the closure
//! computes the same IEEE operations either way. The flag tells the closure whether it may
//! call the explicit AVX2 kernels (the deposit spread, the erosion's steep marks).

/// Call `f(true)` compiled with AVX2 where the CPU supports it, `f(false)` otherwise. Mark
/// the closure `#[inline(always)]`, and the body it calls too: a closure left to itself is
/// compiled as a function of its own, without AVX2. On the single-wheel benchmark that cost
/// 8 % more instructions (2.35 G against 2.17 G, callgrind).
#[inline(always)]
pub fn with_avx2<R>(f: impl FnOnce(bool) -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        #[target_feature(enable = "avx2")]
        fn run<R>(f: impl FnOnce(bool) -> R) -> R {
            f(true)
        }
        // SAFETY: the CPU supports AVX2 (checked just above).
        return unsafe { run(f) };
    }
    f(false)
}
