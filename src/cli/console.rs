//! Printing for the command line that never panics: a closed or failing standard output or
//! error (`run … 2>&1 | head -1`) drops the line, and the program goes on.

/// Write a line to standard output; a closed or failing output is ignored.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($arg)*);
    }};
}

/// Write a line to standard error; a closed or failing output is ignored.
macro_rules! tell {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr().lock(), $($arg)*);
    }};
}

pub(crate) use {say, tell};
