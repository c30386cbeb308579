//! Trial files (`inputData.xsd`): which `.sto` files hold a trial's MTU lengths, moment arms
//! (one file per DOF), excitations and external (inverse-dynamics) torques. Relative paths are
//! resolved from the folder of the XML file, as CEINMS resolves them.

use std::path::{Path, PathBuf};

use crate::error::Result;
use crate::xml::{Element, XmlWriter, parse_xml, read_xml_file};

/// The files of one trial, with absolute (or caller-relative) paths.
#[derive(Debug, Clone, PartialEq)]
pub struct InputData {
    /// `muscleTendonLengthFile`: MTU lengths, m, one column per MTU.
    pub muscle_tendon_length_file: PathBuf,
    /// `excitationsFile` (or `emgFile`): the input signals of the excitation generator.
    pub excitations_file: PathBuf,
    /// `momentArmsFiles`: (DOF name, file) in the file's order; moment arms in m.
    pub moment_arms_files: Vec<(String, PathBuf)>,
    /// `externalTorquesFile`: joint moments, N·m, columns `<dof>_moment`.
    pub external_torques_file: Option<PathBuf>,
}

impl InputData {
    /// The moment-arm file of `dof`.
    pub fn moment_arms_file(&self, dof: &str) -> Option<&Path> {
        self.moment_arms_files
            .iter()
            .find(|(d, _)| d == dof)
            .map(|(_, p)| p.as_path())
    }
}

/// Reads a trial file; relative paths inside are resolved from its folder.
pub fn read_input_data(path: impl AsRef<Path>) -> Result<InputData> {
    let path = path.as_ref();
    read_xml_file(path, |root| input_data_from_xml(root, base_dir(path)))
}

/// Parses the text of a trial file; relative paths are resolved from `base`.
pub fn parse_input_data(text: &str, path: impl AsRef<Path>, base: &Path) -> Result<InputData> {
    parse_xml(text, path.as_ref(), |root| input_data_from_xml(root, base))
}

fn base_dir(path: &Path) -> &Path {
    path.parent().unwrap_or(Path::new(""))
}

fn input_data_from_xml(root: Element<'_, '_>, base: &Path) -> Result<InputData> {
    if root.tag() != "inputData" {
        return Err(root.error(format!(
            "a trial file starts with <inputData>, not <{}>",
            root.tag()
        )));
    }
    root.only(&[
        "muscleTendonLengthFile",
        "excitationsFile",
        "emgFile",
        "momentArmsFiles",
        "externalTorquesFile",
    ])?;
    let file = |e: Element<'_, '_>| -> Result<PathBuf> { Ok(base.join(e.token()?)) };
    let arms = root.required("momentArmsFiles")?;
    arms.only(&["momentArmsFile"])?;
    let mut moment_arms_files: Vec<(String, PathBuf)> = Vec::new();
    for m in arms.all("momentArmsFile") {
        let dof = m
            .attribute("dofName")
            .map(str::trim)
            .filter(|d| !d.is_empty())
            .ok_or_else(|| m.error("<momentArmsFile> has no dofName"))?;
        if moment_arms_files.iter().any(|(d, _)| d == dof) {
            return Err(m.error(format!("DOF '{dof}' has two moment-arm files")));
        }
        moment_arms_files.push((dof.to_string(), file(m)?));
    }
    Ok(InputData {
        muscle_tendon_length_file: file(root.required("muscleTendonLengthFile")?)?,
        excitations_file: file(root.required_any(&["excitationsFile", "emgFile"])?)?,
        moment_arms_files,
        external_torques_file: root.child("externalTorquesFile").map(file).transpose()?,
    })
}

/// The text of a trial file holding `data`'s paths as they are (make them relative to the
/// folder the file will be written in first, if they should be).
pub fn format_input_data(data: &InputData) -> String {
    let path = |p: &Path| p.to_string_lossy().into_owned();
    let mut w = XmlWriter::new();
    w.open("inputData", &[]);
    w.leaf(
        "muscleTendonLengthFile",
        &[],
        &path(&data.muscle_tendon_length_file),
    );
    w.leaf("excitationsFile", &[], &path(&data.excitations_file));
    w.open("momentArmsFiles", &[]);
    for (dof, file) in &data.moment_arms_files {
        w.leaf("momentArmsFile", &[("dofName", dof)], &path(file));
    }
    w.close();
    if let Some(t) = &data.external_torques_file {
        w.leaf("externalTorquesFile", &[], &path(t));
    }
    w.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_resolve_from_the_folder() {
        let text = "<inputData><muscleTendonLengthFile>lmt.sto</muscleTendonLengthFile>\
            <emgFile>../emg/e.sto</emgFile><momentArmsFiles>\
            <momentArmsFile dofName=\"knee_angle_r\">ma.sto</momentArmsFile></momentArmsFiles>\
            </inputData>";
        let d = parse_input_data(text, "t.xml", Path::new("/data/trial")).unwrap();
        assert_eq!(
            d.muscle_tendon_length_file,
            Path::new("/data/trial/lmt.sto")
        );
        assert_eq!(d.excitations_file, Path::new("/data/trial/../emg/e.sto"));
        assert_eq!(
            d.moment_arms_file("knee_angle_r"),
            Some(Path::new("/data/trial/ma.sto"))
        );
        assert_eq!(d.external_torques_file, None);
        let again = parse_input_data(&format_input_data(&d), "x", Path::new("/elsewhere")).unwrap();
        assert_eq!(again, d, "absolute paths stay as they are");
    }

    #[test]
    fn missing_dof_name_is_located() {
        let text = "<inputData>\n<momentArmsFiles>\n<momentArmsFile>ma.sto</momentArmsFile>\
            </momentArmsFiles></inputData>";
        let err = parse_input_data(text, "t.xml", Path::new(""))
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("t.xml:3:1:"), "{err}");
    }
}
