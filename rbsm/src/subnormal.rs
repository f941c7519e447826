//! Flush-to-zero in the step kernel: subnormal numbers are treated as zero while a kernel leaf
//! runs, and the thread's floating-point mode is restored when it returns.
//!
//! # Why
//! A wave front in the lattice is preceded by a numerical precursor: ahead of the front the
//! displacements decay super-exponentially, through the subnormal range (below
//! 2.2250738585072014e-308) to zero. Each arithmetic operation on a subnormal costs tens to
//! hundreds of cycles on current x86-64 and many aarch64 cores; on the paper's scene 23 000 u2
//! values are subnormal at t = 0.25 ms and the whole-domain run took twice the plain step's time.
//!
//! # What changes
//! With flushing, a subnormal result becomes ±0 (FTZ) and a subnormal operand is read as ±0
//! (DAZ). Only quantities below 2.2e-308 in magnitude change; every value the simulator reports
//! changes by less than 1e-300 absolute (tested in `tests/simulator/subnormal.rs`). Normal numbers,
//! and so every physically meaningful result, are computed exactly as before.
//!
//! # How
//! x86-64: the FTZ (bit 15) and DAZ (bit 6) bits of MXCSR, which govern SSE and AVX arithmetic.
//! aarch64: the FZ bit (24) of FPCR, which governs scalar and Advanced SIMD arithmetic. Other
//! targets: nothing is changed (the results are then the IEEE ones, and only slower).
//!
//! The mode is set per kernel leaf, on whichever rayon worker runs it, and restored by the
//! guard's `Drop`: no thread is left in a non-IEEE mode outside the kernel, and code that runs
//! on the same worker between leaves (another test, another rayon job) is unaffected. Setting
//! the control register costs a few tens of cycles per leaf of up to 6144 blocks.

/// Flush-to-zero and denormals-are-zero for as long as it lives (restores the mode on drop).
#[must_use = "the mode is restored when the guard is dropped"]
pub struct FlushToZero {
    saved: Option<u64>,
}

impl FlushToZero {
    /// Turns flushing on for this thread if `enable` (else does nothing) until the guard drops.
    #[inline]
    pub fn new(enable: bool) -> Self {
        if !enable {
            return FlushToZero { saved: None };
        }
        let saved = imp::read();
        let wanted = saved | imp::FLUSH_BITS;
        if wanted != saved {
            imp::write(wanted);
        }
        FlushToZero { saved: Some(saved) }
    }

    /// Whether this target supports flushing (x86-64 or aarch64).
    pub const SUPPORTED: bool = imp::SUPPORTED;
}

impl Drop for FlushToZero {
    #[inline]
    fn drop(&mut self) {
        if let Some(saved) = self.saved
            && imp::read() != saved
        {
            imp::write(saved);
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod imp {
    use std::arch::asm;

    pub const SUPPORTED: bool = true;
    /// MXCSR: FTZ (bit 15) | DAZ (bit 6).
    pub const FLUSH_BITS: u64 = (1 << 15) | (1 << 6);

    #[inline]
    pub fn read() -> u64 {
        let mut csr: u32 = 0;
        // SAFETY: stmxcsr stores the 32-bit MXCSR into the given, valid, aligned location.
        unsafe { asm!("stmxcsr [{}]", in(reg) &mut csr, options(nostack, preserves_flags)) };
        u64::from(csr)
    }

    #[inline]
    pub fn write(v: u64) {
        let csr = v as u32;
        // SAFETY: ldmxcsr loads a value read from MXCSR with only FTZ/DAZ changed; no reserved
        // bit is set, so it cannot fault.
        unsafe { asm!("ldmxcsr [{}]", in(reg) &csr, options(nostack, preserves_flags, readonly)) };
    }
}

#[cfg(target_arch = "aarch64")]
mod imp {
    use std::arch::asm;

    pub const SUPPORTED: bool = true;
    /// FPCR: FZ (bit 24).
    pub const FLUSH_BITS: u64 = 1 << 24;

    #[inline]
    pub fn read() -> u64 {
        let v: u64;
        // SAFETY: reading FPCR has no side effect.
        unsafe { asm!("mrs {}, fpcr", out(reg) v, options(nomem, nostack, preserves_flags)) };
        v
    }

    #[inline]
    pub fn write(v: u64) {
        // SAFETY: writes back a value read from FPCR with only FZ changed.
        unsafe { asm!("msr fpcr, {}", in(reg) v, options(nomem, nostack, preserves_flags)) };
    }
}

#[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
mod imp {
    pub const SUPPORTED: bool = false;
    pub const FLUSH_BITS: u64 = 0;

    #[inline]
    pub fn read() -> u64 {
        0
    }

    #[inline]
    pub fn write(_: u64) {}
}

#[cfg(test)]
mod tests {
    use super::FlushToZero;
    use std::hint::black_box;

    const TINY: f64 = 1e-310; // subnormal

    #[test]
    fn flushes_inside_and_restores_after() {
        let x = black_box(TINY);
        assert!(x * black_box(1.0) != 0.0, "IEEE mode before");
        {
            let _g = FlushToZero::new(true);
            let y = black_box(x) * black_box(1.0);
            if FlushToZero::SUPPORTED {
                assert_eq!(y, 0.0, "flushed inside the guard");
            }
        }
        assert!(black_box(x) * black_box(1.0) != 0.0, "IEEE mode restored");
    }

    #[test]
    fn disabled_guard_changes_nothing() {
        let _g = FlushToZero::new(false);
        assert!(black_box(TINY) * black_box(1.0) != 0.0);
    }

    #[test]
    fn normal_numbers_are_untouched() {
        let a = black_box(f64::MIN_POSITIVE * 3.0);
        let b = black_box(0.75);
        let ieee = a * b;
        let _g = FlushToZero::new(true);
        assert_eq!(black_box(a) * black_box(b), ieee);
    }
}
