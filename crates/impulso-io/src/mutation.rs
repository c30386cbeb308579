//! Mutation testing of file readers (cargo feature `mutation`, for tests): proptest strategies
//! that damage the bytes of a valid file the way disks, editors and people do (bits flipped,
//! bytes overwritten, the file cut short, a range deleted or copied elsewhere, a hostile token
//! spliced in), and a runner that fails a case that does not finish in bounded time.
//!
//! ```
//! use proptest::prelude::*;
//! use impulso_io::mutation::{apply, mutations};
//! proptest!(|(m in mutations())| {
//!     let damaged = apply(b"time\tx\n0\t1\n", &m);
//!     prop_assert!(damaged.len() < 1 << 20);
//! });
//! ```

use std::sync::mpsc;
use std::time::Duration;

use proptest::prelude::*;
use proptest::sample::Index;

/// One way of damaging a file.
#[derive(Debug, Clone)]
pub enum Mutation {
    /// Flip one bit of one byte.
    FlipBit(Index, u8),
    /// Overwrite one byte.
    SetByte(Index, u8),
    /// Cut the file short at a position (a truncated copy, a full disk).
    Truncate(Index),
    /// Delete a range of up to 64 bytes.
    Delete(Index, usize),
    /// Copy a range of up to 256 bytes to another position (a splice of the file with
    /// itself: repeated lines, elements, blocks).
    Splice(Index, usize, Index),
    /// Insert a token that readers must handle: special numbers, markup, separators.
    Insert(Index, &'static str),
}

/// Tokens spliced into files: numbers at and beyond `f64`'s range, non-numbers, markup that
/// XML readers must refuse, separators and line ends, a BOM, a NUL.
pub const TOKENS: [&str; 20] = [
    "nan",
    "inf",
    "-inf",
    "1e308",
    "1e309",
    "-1e300",
    "1e-320",
    "0",
    "-0",
    "99999999999999999999",
    "<!DOCTYPE x [<!ENTITY a \"aaaaaaaaaa\">]>",
    "&a;",
    "<mtu>",
    "</",
    "\"",
    ",",
    "\t",
    "\n",
    "\u{feff}",
    "\0",
];

/// A strategy for one mutation.
pub fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        3 => (any::<Index>(), 0u8..8).prop_map(|(i, b)| Mutation::FlipBit(i, b)),
        2 => (any::<Index>(), any::<u8>()).prop_map(|(i, b)| Mutation::SetByte(i, b)),
        1 => any::<Index>().prop_map(Mutation::Truncate),
        1 => (any::<Index>(), 1usize..64).prop_map(|(i, n)| Mutation::Delete(i, n)),
        1 => (any::<Index>(), 1usize..256, any::<Index>())
            .prop_map(|(i, n, j)| Mutation::Splice(i, n, j)),
        2 => (any::<Index>(), prop::sample::select(TOKENS.to_vec()))
            .prop_map(|(i, t)| Mutation::Insert(i, t)),
    ]
}

/// A strategy for one to four mutations applied in turn.
pub fn mutations() -> impl Strategy<Value = Vec<Mutation>> {
    prop::collection::vec(mutation(), 1..=4)
}

/// `bytes` with `mutations` applied in order.
pub fn apply(bytes: &[u8], mutations: &[Mutation]) -> Vec<u8> {
    let mut out = bytes.to_vec();
    for m in mutations {
        let at = |i: &Index, len: usize| if len == 0 { 0 } else { i.index(len) };
        match m {
            Mutation::FlipBit(i, bit) => {
                if !out.is_empty() {
                    let k = at(i, out.len());
                    out[k] ^= 1 << bit;
                }
            }
            Mutation::SetByte(i, b) => {
                if !out.is_empty() {
                    let k = at(i, out.len());
                    out[k] = *b;
                }
            }
            Mutation::Truncate(i) => {
                let k = at(i, out.len());
                out.truncate(k);
            }
            Mutation::Delete(i, n) => {
                let k = at(i, out.len());
                let end = (k + n).min(out.len());
                out.drain(k..end);
            }
            Mutation::Splice(i, n, j) => {
                let k = at(i, out.len());
                let end = (k + n).min(out.len());
                let piece = out[k..end].to_vec();
                let to = at(j, out.len() + 1);
                out.splice(to..to, piece);
            }
            Mutation::Insert(i, token) => {
                let k = at(i, out.len() + 1);
                out.splice(k..k, token.bytes());
            }
        }
    }
    out
}

/// Runs `f` on another thread and returns its result, or `Err` naming `what` when it takes
/// longer than `limit` (a hang) or panics. The thread of a hung case is left behind; the
/// test fails anyway.
pub fn within<T: Send + 'static>(
    what: &str,
    limit: Duration,
    f: impl FnOnce() -> T + Send + 'static,
) -> Result<T, String> {
    let (send, receive) = mpsc::channel();
    let worker = std::thread::Builder::new()
        .name(format!("mutation case: {what}"))
        .spawn(move || {
            let _ = send.send(f());
        })
        .map_err(|e| format!("{what}: cannot start a thread: {e}"))?;
    match receive.recv_timeout(limit) {
        Ok(value) => {
            let _ = worker.join();
            Ok(value)
        }
        Err(mpsc::RecvTimeoutError::Timeout) => {
            Err(format!("{what}: no answer within {limit:?} (a hang)"))
        }
        Err(mpsc::RecvTimeoutError::Disconnected) => Err(format!("{what}: panicked")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;

    #[test]
    fn mutations_change_the_bytes_within_bounds() {
        let original = b"time\tx\n0\t1\n0.01\t2\n".to_vec();
        let mut runner = TestRunner::deterministic();
        let mut changed = 0;
        for _ in 0..200 {
            let m = mutations().new_tree(&mut runner).unwrap().current();
            let damaged = apply(&original, &m);
            assert!(damaged.len() <= original.len() * 64 + 4 * 64);
            changed += usize::from(damaged != original);
        }
        assert!(changed > 150, "{changed}");
        assert_eq!(within("quick", Duration::from_secs(5), || 1 + 1), Ok(2));
        assert!(
            within("slow", Duration::from_millis(10), || std::thread::sleep(
                Duration::from_secs(1)
            ))
            .is_err()
        );
    }
}
