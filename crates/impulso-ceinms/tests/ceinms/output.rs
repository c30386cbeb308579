//! CEINMS's output format: Impulso's writer gives back CEINMS's own files byte for byte.

use impulso_ceinms::{CeinmsOutput, format_ceinms_output};

use crate::common::outputs_stiff;

#[test]
fn rewriting_ceinms_outputs_gives_the_same_bytes() {
    let mut checked = 0;
    for name in CeinmsOutput::OPEN_LOOP {
        let path = outputs_stiff().join(format!("{}.sto", name.file_stem()));
        if !path.exists() {
            continue; // NormFiberVelocities.sto is not shipped
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let series = impulso_io::read_storage(&path).unwrap().series;
        let ours = format_ceinms_output(&series);
        if ours != text {
            let line = ours
                .lines()
                .zip(text.lines())
                .position(|(a, b)| a != b)
                .unwrap_or(0);
            panic!(
                "{name}.sto differs at line {}:\n ours:   {:?}\n CEINMS: {:?}",
                line + 1,
                ours.lines().nth(line),
                text.lines().nth(line)
            );
        }
        checked += 1;
    }
    assert_eq!(checked, 7);
}
