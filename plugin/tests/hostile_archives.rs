//! The FMU importer refuses hostile or broken archives with a named error, writing nothing
//! outside its own temporary folder. Each archive is built here.

mod common;

use std::io::Write;
use std::path::{Path, PathBuf};
use suspension_rapier::{FmuError, FmuShock, FmuShockOptions, PluginError, ShockParams};
use zip::write::SimpleFileOptions;

/// modelDescription.xml and the binary of the real Shock FMU.
fn real_parts() -> (String, Vec<u8>) {
    let file = std::fs::File::open(common::shock_fmu_path()).unwrap();
    let mut zip = zip::ZipArchive::new(file).unwrap();
    let mut md = String::new();
    std::io::Read::read_to_string(&mut zip.by_name("modelDescription.xml").unwrap(), &mut md)
        .unwrap();
    let mut so = Vec::new();
    std::io::Read::read_to_end(
        &mut zip
            .by_name("binaries/linux64/ChangingStiffnessShock.so")
            .unwrap(),
        &mut so,
    )
    .unwrap();
    (md, so)
}

enum Entry<'a> {
    File(&'a str, &'a [u8]),
    Dir(&'a str),
    Symlink(&'a str, &'a str),
}

fn build(dir: &Path, name: &str, entries: &[Entry]) -> PathBuf {
    let path = dir.join(name);
    let mut w = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let opts = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    for e in entries {
        match e {
            Entry::File(n, data) => {
                w.start_file(*n, opts).unwrap();
                w.write_all(data).unwrap();
            }
            Entry::Dir(n) => w.add_directory(*n, opts).unwrap(),
            Entry::Symlink(n, target) => w.add_symlink(*n, *target, opts).unwrap(),
        }
    }
    w.finish().unwrap();
    path
}

/// Imports `archive` with its temporary folder under a fresh `root` and checks that nothing is
/// left in `root` or written next to it; returns the error.
fn refuse(archive: &Path, options: FmuShockOptions) -> FmuError {
    let outside = tempfile::tempdir().unwrap();
    let root = outside.path().join("importer-root");
    std::fs::create_dir(&root).unwrap();
    let opts = FmuShockOptions {
        temp_root: Some(root.clone()),
        ..options
    };
    let err = match FmuShock::load(archive, ShockParams::default(), 2239.2128, &opts) {
        Ok(_) => panic!("{} was accepted", archive.display()),
        Err(PluginError::Fmu(e)) => e,
        Err(e) => panic!("unexpected error kind: {e}"),
    };
    let left: Vec<_> = std::fs::read_dir(&root).unwrap().collect();
    assert!(
        left.is_empty(),
        "{}: files left in the importer's folder",
        archive.display()
    );
    let around: Vec<_> = std::fs::read_dir(outside.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        around.len(),
        1,
        "written outside the importer's folder: {around:?}"
    );
    println!("{}: {err}", archive.file_name().unwrap().to_string_lossy());
    err
}

#[test]
fn zip_slip_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let a = build(
        d.path(),
        "slip.fmu",
        &[
            Entry::File("../evil.txt", b"x"),
            Entry::File("modelDescription.xml", b"<x/>"),
        ],
    );
    assert!(
        matches!(refuse(&a, FmuShockOptions::default()), FmuError::UnsafePath(p) if p == "../evil.txt")
    );
    let a = build(
        d.path(),
        "slip2.fmu",
        &[Entry::File("binaries/../../evil.txt", b"x")],
    );
    assert!(matches!(
        refuse(&a, FmuShockOptions::default()),
        FmuError::UnsafePath(_)
    ));
}

#[test]
fn absolute_paths_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let target = d.path().join("abs-evil.txt");
    let name = target.to_string_lossy().into_owned();
    let a = build(d.path(), "abs.fmu", &[Entry::File(&name, b"x")]);
    assert!(matches!(
        refuse(&a, FmuShockOptions::default()),
        FmuError::UnsafePath(_)
    ));
    assert!(!target.exists(), "the absolute entry was written");
    let a = build(d.path(), "drive.fmu", &[Entry::File("C:\\evil.txt", b"x")]);
    assert!(matches!(
        refuse(&a, FmuShockOptions::default()),
        FmuError::UnsafePath(_)
    ));
}

#[test]
fn symlinks_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let a = build(
        d.path(),
        "link.fmu",
        &[Entry::Symlink("binaries/linux64/x.so", "/etc/passwd")],
    );
    assert!(matches!(
        refuse(&a, FmuShockOptions::default()),
        FmuError::Symlink(_)
    ));
}

#[test]
fn size_bombs_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let zeros = vec![0u8; 8 * 1024 * 1024];
    let a = build(
        d.path(),
        "bomb.fmu",
        &[
            Entry::File("modelDescription.xml", b"<x/>"),
            Entry::File("documentation/zeros.bin", &zeros),
        ],
    );
    assert!(
        std::fs::metadata(&a).unwrap().len() < 100_000,
        "the bomb should compress well"
    );
    let opts = FmuShockOptions {
        max_unpacked_bytes: 1024 * 1024,
        ..FmuShockOptions::default()
    };
    assert!(matches!(
        refuse(&a, opts),
        FmuError::TooLarge { limit: 1048576, .. }
    ));
}

/// Overwrites the uncompressed size of entry `name` in its local and central headers.
fn lie_about_size(archive: &Path, name: &str, size: u32) {
    let mut b = std::fs::read(archive).unwrap();
    let mut patched = 0;
    // (signature, offset of the uncompressed size, of the name length, of the name)
    for (sig, at_size, at_len, at_name) in
        [(b"PK\x03\x04", 22, 26, 30), (b"PK\x01\x02", 24, 28, 46)]
    {
        let mut i = 0;
        while let Some(k) = b[i..].windows(4).position(|w| w == sig) {
            let h = i + k;
            let n = u16::from_le_bytes([b[h + at_len], b[h + at_len + 1]]) as usize;
            if b.get(h + at_name..h + at_name + n) == Some(name.as_bytes()) {
                b[h + at_size..h + at_size + 4].copy_from_slice(&size.to_le_bytes());
                patched += 1;
            }
            i = h + 4;
        }
    }
    assert_eq!(patched, 2, "local and central header of {name}");
    std::fs::write(archive, b).unwrap();
}

/// The headers claim 100 bytes, the entry inflates to 8 MiB: the bytes actually written are
/// counted and the import stops at the limit.
#[test]
fn size_bombs_with_lying_headers_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let zeros = vec![0u8; 8 * 1024 * 1024];
    let a = build(
        d.path(),
        "liar.fmu",
        &[
            Entry::File("modelDescription.xml", b"<x/>"),
            Entry::File("documentation/zeros.bin", &zeros),
        ],
    );
    lie_about_size(&a, "documentation/zeros.bin", 100);
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&a).unwrap()).unwrap();
    let declared: u64 = (0..zip.len())
        .map(|i| zip.by_index_raw(i).unwrap().size())
        .sum();
    assert!(declared < 1024, "the headers should lie ({declared} B)");
    let opts = FmuShockOptions {
        max_unpacked_bytes: 1024 * 1024,
        ..FmuShockOptions::default()
    };
    assert!(matches!(
        refuse(&a, opts),
        FmuError::TooLarge { limit: 1048576, entry } if entry == "documentation/zeros.bin"
    ));
}

/// The real description and binary with the CoSimulation `modelIdentifier` replaced.
fn with_model_identifier(id: &str) -> String {
    let (md, _) = real_parts();
    // In the CoSimulation element (the loader's), whichever interface element comes first.
    let forged = md.replace(
        "<CoSimulation modelIdentifier=\"ChangingStiffnessShock\"",
        &format!("<CoSimulation modelIdentifier=\"{id}\""),
    );
    assert_ne!(forged, md, "the description names its modelIdentifier");
    forged
}

/// A working FMU binary outside the archive, which a path in `modelIdentifier` would reach.
fn library_outside(d: &Path) -> PathBuf {
    let (_, so) = real_parts();
    let lib = d.join("outside-lib.so");
    std::fs::write(&lib, so).unwrap();
    lib
}

#[test]
fn absolute_model_identifier_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let lib = library_outside(d.path());
    let id = lib.with_extension("").to_string_lossy().into_owned();
    assert!(id.starts_with('/'));
    let md = with_model_identifier(&id);
    let a = build(
        d.path(),
        "abs-id.fmu",
        &[
            Entry::File("modelDescription.xml", md.as_bytes()),
            Entry::Dir("binaries/linux64/"),
        ],
    );
    assert!(
        matches!(refuse(&a, FmuShockOptions::default()), FmuError::InvalidModelIdentifier(i) if i == id)
    );
}

#[test]
fn climbing_model_identifier_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let lib = library_outside(d.path());
    // Up past the root (extra `..` stay there), then down to the library.
    let id = format!(
        "{}{}",
        "../".repeat(64),
        lib.with_extension("")
            .to_string_lossy()
            .trim_start_matches('/')
    );
    let md = with_model_identifier(&id);
    let a = build(
        d.path(),
        "climb-id.fmu",
        &[
            Entry::File("modelDescription.xml", md.as_bytes()),
            // The folder exists, so `binaries/linux64/../..` resolves.
            Entry::Dir("binaries/linux64/"),
        ],
    );
    assert!(matches!(
        refuse(&a, FmuShockOptions::default()),
        FmuError::InvalidModelIdentifier(_)
    ));
    for bad in ["", "a/b", "a\\b", "..", "a.b", "1abc", "x\u{e9}", "C:x"] {
        let md = with_model_identifier(bad);
        let a = build(
            d.path(),
            "bad-id.fmu",
            &[Entry::File("modelDescription.xml", md.as_bytes())],
        );
        assert!(
            matches!(
                refuse(&a, FmuShockOptions::default()),
                FmuError::InvalidModelIdentifier(_)
            ),
            "{bad:?}"
        );
    }
}

#[test]
fn not_a_zip_and_missing_description_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("text.fmu");
    std::fs::write(&p, b"not a zip").unwrap();
    assert!(matches!(
        refuse(&p, FmuShockOptions::default()),
        FmuError::NotAZip(_)
    ));
    let a = build(
        d.path(),
        "nomd.fmu",
        &[Entry::File("documentation/index.html", b"<html/>")],
    );
    assert!(matches!(
        refuse(&a, FmuShockOptions::default()),
        FmuError::MissingModelDescription
    ));
}

#[test]
fn missing_binary_is_refused() {
    let (md, _) = real_parts();
    let d = tempfile::tempdir().unwrap();
    let a = build(
        d.path(),
        "nobin.fmu",
        &[Entry::File("modelDescription.xml", md.as_bytes())],
    );
    assert!(
        matches!(refuse(&a, FmuShockOptions::default()), FmuError::MissingBinary(b) if b.contains("linux64"))
    );
}

#[test]
fn missing_fmi2_symbols_are_refused() {
    let (md, _) = real_parts();
    let libm = std::fs::read("/lib/x86_64-linux-gnu/libm.so.6")
        .expect("libm to stand in for a binary without fmi2 symbols");
    let d = tempfile::tempdir().unwrap();
    let a = build(
        d.path(),
        "nosym.fmu",
        &[
            Entry::File("modelDescription.xml", md.as_bytes()),
            Entry::File("binaries/linux64/ChangingStiffnessShock.so", &libm),
        ],
    );
    assert!(
        matches!(refuse(&a, FmuShockOptions::default()), FmuError::MissingSymbol(s) if s.starts_with("fmi2"))
    );
}

#[test]
fn wrong_guid_is_refused() {
    let (md, so) = real_parts();
    let start = md.find("guid=\"").unwrap() + 6;
    let end = start + md[start..].find('"').unwrap();
    let real_guid = md[start..end].to_string();
    let forged = md.replacen(&real_guid, "{00000000-0000-0000-0000-000000000000}", 1);
    let d = tempfile::tempdir().unwrap();
    // The FMU refuses to instantiate with a GUID that is not its own, and says why.
    let a = build(
        d.path(),
        "guid.fmu",
        &[
            Entry::File("modelDescription.xml", forged.as_bytes()),
            Entry::File("binaries/linux64/ChangingStiffnessShock.so", &so),
        ],
    );
    match refuse(&a, FmuShockOptions::default()) {
        FmuError::InstantiateFailed(msg) => assert!(!msg.is_empty(), "no logged reason"),
        e => panic!("unexpected {e}"),
    }
    // The importer refuses an FMU whose GUID is not the one the caller expects.
    let opts = FmuShockOptions {
        expected_guid: Some("{11111111-1111-1111-1111-111111111111}".into()),
        ..FmuShockOptions::default()
    };
    assert!(matches!(
        refuse(&common::shock_fmu_path(), opts),
        FmuError::GuidMismatch { .. }
    ));
}

#[test]
fn missing_variable_is_refused() {
    let (md, so) = real_parts();
    let broken = md.replacen("name=\"preload\"", "name=\"preload_renamed\"", 1);
    assert_ne!(broken, md, "the description has a preload variable");
    let d = tempfile::tempdir().unwrap();
    let a = build(
        d.path(),
        "novar.fmu",
        &[
            Entry::File("modelDescription.xml", broken.as_bytes()),
            Entry::File("binaries/linux64/ChangingStiffnessShock.so", &so),
        ],
    );
    assert!(
        matches!(refuse(&a, FmuShockOptions::default()), FmuError::Variable { name, .. } if name == "preload")
    );
}

#[test]
fn the_real_fmu_loads_and_frees() {
    let root = tempfile::tempdir().unwrap();
    let opts = FmuShockOptions {
        temp_root: Some(root.path().to_path_buf()),
        ..FmuShockOptions::default()
    };
    let shock = FmuShock::load(
        &common::shock_fmu_path(),
        ShockParams::default(),
        2239.2128,
        &opts,
    )
    .unwrap();
    assert!(shock.fmi_version().starts_with("2."));
    assert_eq!(std::fs::read_dir(root.path()).unwrap().count(), 1);
    drop(shock);
    assert_eq!(
        std::fs::read_dir(root.path()).unwrap().count(),
        0,
        "temporary folder not removed on drop"
    );
}

/// A named pipe as the FMU is refused without opening it (an open blocks until a writer
/// comes: before the check moved ahead of the open, `rapier-demo --backend fmu --fmu PIPE`
/// hung); a folder likewise. Each within 10 s, measured in milliseconds.
#[test]
fn a_pipe_or_a_folder_as_the_fmu_is_refused_at_once() {
    let d = tempfile::tempdir().unwrap();
    let pipe = d.path().join("shock.fmu");
    assert!(std::process::Command::new("mkfifo")
        .arg(&pipe)
        .status()
        .unwrap()
        .success());
    for p in [pipe, d.path().to_path_buf()] {
        let (tx, rx) = std::sync::mpsc::channel();
        let q = p.clone();
        std::thread::spawn(move || tx.send(format!("{}", refuse(&q, FmuShockOptions::default()))));
        let e = rx
            .recv_timeout(std::time::Duration::from_secs(10))
            .unwrap_or_else(|_| panic!("{} blocked", p.display()));
        assert!(e.contains("not a regular file"), "{e}");
    }
}

/// An FMI 3.0 FMU is refused for its version, by name (it was "missing field `@guid`": FMI
/// 3.0 descriptions carry an `instantiationToken` instead).
#[test]
fn an_fmi3_description_is_refused_for_its_version() {
    let d = tempfile::tempdir().unwrap();
    let md = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Shock" instantiationToken="{00000000-0000-0000-0000-000000000000}">
  <CoSimulation modelIdentifier="Shock"/>
</fmiModelDescription>"#;
    let a = build(
        d.path(),
        "fmi3.fmu",
        &[Entry::File("modelDescription.xml", md.as_bytes())],
    );
    match refuse(&a, FmuShockOptions::default()) {
        FmuError::InvalidModelDescription(m) => {
            assert!(m.contains("fmiVersion 3.0 is not 2.0"), "{m}")
        }
        other => panic!("{other}"),
    }
}
