//! clients/c/edm_msgs.h compiles with the system C compiler (`cc`), C11, warnings as errors,
//! so its `_Static_assert`s of every offset, size and alignment hold; a header with one
//! offset wrong does not compile (the asserts can fail).

use std::path::{Path, PathBuf};
use std::process::Command;

fn compile(header: &Path, language: &str, standard: &str, compiler: &str) -> (bool, String) {
    let out = Command::new(compiler)
        .args([
            standard,
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-fsyntax-only",
            "-x",
        ])
        .arg(language)
        .arg(header)
        .output()
        .unwrap_or_else(|e| panic!("running the system compiler `{compiler}`: {e}"));
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("edm-interface-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("creating a scratch directory");
    dir.join(name)
}

#[test]
fn the_generated_header_compiles_and_its_asserts_hold() {
    let doc = edm_interface::interface().unwrap();
    let header = scratch("edm_msgs.h");
    std::fs::write(&header, edm_interface::to_c_header(&doc)).unwrap();
    let (ok, errors) = compile(&header, "c", "-std=c11", "cc");
    assert!(ok, "cc rejected the header:\n{errors}");
    if Command::new("c++").arg("--version").output().is_ok() {
        let (ok, errors) = compile(&header, "c++", "-std=c++11", "c++");
        assert!(ok, "c++ rejected the header:\n{errors}");
    }

    // One wrong offset in the description: the header must not compile.
    let mut wrong = doc.clone();
    let q = wrong.messages[0]
        .fields
        .iter_mut()
        .find(|f| f.name == "q")
        .unwrap();
    q.offset += 8;
    let bad = scratch("edm_msgs_bad.h");
    std::fs::write(&bad, edm_interface::to_c_header(&wrong)).unwrap();
    let (ok, errors) = compile(&bad, "c", "-std=c11", "cc");
    let _ = std::fs::remove_dir_all(header.parent().unwrap());
    assert!(!ok, "a wrong offset compiled");
    assert!(errors.contains("JointCommand.q"), "{errors}");
}
