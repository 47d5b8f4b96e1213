//! Embeds the git commit the binary was built from (benchmark provenance).

fn main() {
    let commit = std::process::Command::new("git")
        .args(["describe", "--always", "--dirty", "--abbrev=10"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=RRTFORMER_GIT_COMMIT={commit}");
    for path in [".git/HEAD", ".git/index", "src"] {
        println!("cargo:rerun-if-changed={path}");
    }
}
