use super::*;

#[test]
fn vary_needs_a_key_and_values() {
    assert!(parse_vary("sph.alpha=0.5,1").is_ok());
    assert!(parse_vary("sph.alpha").is_err());
    assert!(parse_vary("=1").is_err());
    assert!(parse_vary("sph.alpha=1,").is_err());
    let error = parse_vary("particles=400,800").unwrap_err().to_string();
    assert!(error.contains("use --particles 400,800"), "{error}");
}
