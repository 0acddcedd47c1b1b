//! The one run-time choice of instruction set, shared by the bond kernel (`sim::force`) and the
//! observers' strain-energy pass (`sim::observe`): the widest vector instructions the CPU has
//! (AVX-512, AVX2, or portable code). Only IEEE add/mul/sub/div/sqrt/min are used on every path, so
//! every path gives the same bits and results do not depend on the machine.

/// `ISA` constant of the AVX-512 path (`avx512f,avx512dq,avx512vl,avx2`).
pub(crate) const AVX512: u8 = 2;
/// `ISA` constant of the AVX2 path.
pub(crate) const AVX2: u8 = 1;
/// `ISA` constant of the portable path.
pub(crate) const PORTABLE: u8 = 0;

/// The widest instruction set this CPU has, as an `ISA` constant: AVX-512 only with every feature
/// its path enables.
#[inline]
pub(crate) fn detected() -> u8 {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512dq")
            && std::arch::is_x86_feature_detected!("avx512vl")
            && std::arch::is_x86_feature_detected!("avx2")
        {
            return AVX512;
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            return AVX2;
        }
    }
    PORTABLE
}

/// `fn NAME(args) -> R` that calls `BODY::<ISA>(args)` compiled for the [`detected`] instruction
/// set: `BODY` is an `#[inline(always)]` function with a `const ISA: u8` parameter, inlined into one
/// `#[target_feature]` copy per instruction set so that the compiler vectorises it for that set.
macro_rules! dispatch {
    ($(#[$meta:meta])* $vis:vis fn $name:ident($($arg:ident: $ty:ty),* $(,)?) -> $ret:ty => $body:ident) => {
        $(#[$meta])*
        $vis fn $name($($arg: $ty),*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2")]
                unsafe fn avx512($($arg: $ty),*) -> $ret {
                    $body::<{ $crate::sim::isa::AVX512 }>($($arg),*)
                }
                #[target_feature(enable = "avx2")]
                unsafe fn avx2($($arg: $ty),*) -> $ret {
                    $body::<{ $crate::sim::isa::AVX2 }>($($arg),*)
                }
                match $crate::sim::isa::detected() {
                    // SAFETY: the CPU has every feature this copy enables (`isa::detected`).
                    $crate::sim::isa::AVX512 => return unsafe { avx512($($arg),*) },
                    // SAFETY: as above.
                    $crate::sim::isa::AVX2 => return unsafe { avx2($($arg),*) },
                    _ => {}
                }
            }
            $body::<{ $crate::sim::isa::PORTABLE }>($($arg),*)
        }
    };
}
pub(crate) use dispatch;
