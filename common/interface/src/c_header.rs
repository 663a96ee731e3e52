pub fn to_c_header(_d: &crate::Interface) -> String {
    String::new()
}
