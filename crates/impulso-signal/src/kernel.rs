//! The one filtering kernel every path uses (batch, zero-phase, multi-channel, streaming):
//! the transposed direct form II of scipy's `_sosfilt`, run on `L` independent channels in
//! lock-step so that the compiler keeps `L` recursions in flight at once (and vectorises them).
//!
//! For each section, with input `x` and state `(z0, z1)`:
//! `y = b0·x + z0;  z0 ← b1·x − a1·y + z1;  z1 ← b2·x − a2·y`,
//! in that order of operations, so results match scipy's to rounding.

use crate::sos::Section;

/// Channels filtered together by the multi-channel paths.
pub(crate) const LANES: usize = 4;

/// Filter state of one section for `L` channels: `[z0, z1]`, each one value per channel.
pub(crate) type State<const L: usize> = [[f64; L]; 2];

/// Passes one sample of `L` channels through the cascade.
#[inline(always)]
pub(crate) fn step<const L: usize>(
    sections: &[Section],
    state: &mut [State<L>],
    input: [f64; L],
) -> [f64; L] {
    let mut x = input;
    for (s, z) in sections.iter().zip(state.iter_mut()) {
        let [b0, b1, b2] = s.b;
        let [_, a1, a2] = s.a;
        let mut y = [0.0; L];
        for l in 0..L {
            y[l] = b0 * x[l] + z[0][l];
            z[0][l] = b1 * x[l] - a1 * y[l] + z[1][l];
            z[1][l] = b2 * x[l] - a2 * y[l];
        }
        x = y;
    }
    x
}

/// Filters `data` in place, first sample to last.
pub(crate) fn forward<const L: usize>(
    sections: &[Section],
    state: &mut [State<L>],
    data: &mut [[f64; L]],
) {
    dispatch(sections, state, data.iter_mut());
}

/// Filters `data` in place, last sample to first (the backward pass of a zero-phase filter,
/// without reversing the data).
pub(crate) fn backward<const L: usize>(
    sections: &[Section],
    state: &mut [State<L>],
    data: &mut [[f64; L]],
) {
    dispatch(sections, state, data.iter_mut().rev());
}

/// Runs the pass with the number of sections known at compile time (up to 8), so that the
/// whole state stays in registers and the sections' recursions overlap.
fn dispatch<'a, const L: usize, I: Iterator<Item = &'a mut [f64; L]>>(
    sections: &[Section],
    state: &mut [State<L>],
    data: I,
) {
    match sections.len() {
        1 => pass::<L, 1, I>(sections, state, data),
        2 => pass::<L, 2, I>(sections, state, data),
        3 => pass::<L, 3, I>(sections, state, data),
        4 => pass::<L, 4, I>(sections, state, data),
        5 => pass::<L, 5, I>(sections, state, data),
        6 => pass::<L, 6, I>(sections, state, data),
        7 => pass::<L, 7, I>(sections, state, data),
        8 => pass::<L, 8, I>(sections, state, data),
        _ => {
            for v in data {
                *v = step(sections, state, *v);
            }
        }
    }
}

fn pass<'a, const L: usize, const N: usize, I: Iterator<Item = &'a mut [f64; L]>>(
    sections: &[Section],
    state: &mut [State<L>],
    data: I,
) {
    let (Ok(fixed), Ok(z)) = (
        <&[Section; N]>::try_from(sections),
        <&mut [State<L>; N]>::try_from(&mut *state),
    ) else {
        // Unreachable by construction (dispatch matched the length); the generic loop is
        // equivalent anyway.
        for v in data {
            *v = step(sections, state, *v);
        }
        return;
    };
    let fixed: [Section; N] = *fixed;
    let mut local: [State<L>; N] = *z;
    for v in data {
        *v = step(&fixed, &mut local, *v);
    }
    *z = local;
}

/// The state `zi·x` for each lane: the steady state for a constant input `x`.
pub(crate) fn scaled_state<const L: usize>(
    steady: &[[f64; 2]],
    x: [f64; L],
    state: &mut Vec<State<L>>,
) {
    state.clear();
    state.extend(steady.iter().map(|zi| {
        let mut s = [[0.0; L]; 2];
        for l in 0..L {
            s[0][l] = zi[0] * x[l];
            s[1][l] = zi[1] * x[l];
        }
        s
    }));
}
