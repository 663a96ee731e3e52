//! The one fixed-string encoding of every text field (model and joint names, plan notes):
//! UTF-8 in a byte array of `N`, zero padded; the wire layout is the bare `[u8; N]`.

/// `text` in a byte array of `N`: UTF-8, zero padded, truncated at a character boundary if
/// longer than `N` bytes.
pub fn encode_text<const N: usize>(text: &str) -> [u8; N] {
    let mut out = [0u8; N];
    let mut end = text.len().min(N);
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    out[..end].copy_from_slice(&text.as_bytes()[..end]);
    out
}

/// The text in a byte array, up to the first zero; invalid UTF-8 is replaced.
pub fn decode_text<const N: usize>(bytes: &[u8; N]) -> String {
    let end = bytes.iter().position(|&b| b == 0).unwrap_or(N);
    String::from_utf8_lossy(&bytes[..end]).into_owned()
}
