//! The error type of every fallible function of this crate.

/// What was wrong with the input of a function of this crate.
///
/// Every public function checks its arguments and returns one of these instead of
/// panicking. Each variant carries the offending values, and its message says what is
/// expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SignalError {
    /// The signal (or spectrum) has no samples.
    #[error("the signal is empty: at least one sample is needed")]
    EmptySignal,

    /// A sample is NaN or infinite.
    #[error("sample {index} is not finite ({value}): every sample must be a finite number")]
    NonFinite {
        /// Index of the first non-finite sample.
        index: usize,
        /// Its value.
        value: f64,
    },

    /// The sample rate is zero, negative, NaN or infinite.
    #[error("the sample rate must be positive and finite, got {value} Hz")]
    InvalidSampleRate {
        /// The sample rate that was passed, in Hz.
        value: f64,
    },

    /// A segment (window) length of zero was asked for.
    #[error("the segment length must be at least 1 sample, got 0")]
    EmptySegment,

    /// The segment (window) is longer than the signal it is cut from.
    #[error(
        "the segment length ({segment_len} samples) is longer than the signal \
         ({signal_len} samples): use a shorter segment"
    )]
    SegmentLongerThanSignal {
        /// Requested segment length, in samples.
        segment_len: usize,
        /// Length of the signal, in samples.
        signal_len: usize,
    },

    /// The overlap of consecutive segments is not smaller than the segment length.
    #[error(
        "the overlap ({overlap} samples) must be smaller than the segment length \
         ({segment_len} samples)"
    )]
    OverlapTooLarge {
        /// Requested overlap, in samples.
        overlap: usize,
        /// Segment length, in samples.
        segment_len: usize,
    },

    /// The FFT length is shorter than the data it must transform (zero padding only
    /// lengthens).
    #[error(
        "nfft ({nfft}) is shorter than the {segment_len} samples it must transform: \
         nfft must be at least the segment length"
    )]
    NfftTooShort {
        /// Requested FFT length.
        nfft: usize,
        /// Number of samples per transform (signal or segment length).
        segment_len: usize,
    },

    /// The tail window of a response metric holds more samples than the signal.
    #[error(
        "the tail window of {tail_s} s is longer than the signal ({duration_s} s): \
         use a tail no longer than the signal"
    )]
    TailLongerThanSignal {
        /// Requested tail length, in s.
        tail_s: f64,
        /// Duration of the signal, n/fs, in s.
        duration_s: f64,
    },

    /// A numeric parameter is out of its allowed range.
    #[error("{name} must be {expected}, got {value}")]
    InvalidParameter {
        /// Name of the parameter, as in the function signature.
        name: &'static str,
        /// The value that was passed.
        value: f64,
        /// What is allowed, e.g. "positive and finite".
        expected: &'static str,
    },

    /// Two slices that must be of equal length are not.
    #[error(
        "{frequencies} frequencies but {values} values were given: both slices must have \
         the same length"
    )]
    LengthMismatch {
        /// Length of the frequency slice.
        frequencies: usize,
        /// Length of the value slice.
        values: usize,
    },

    /// The window coefficients sum to zero, so no amplitude normalization exists.
    #[error("the window coefficients sum to zero: the window cannot normalize a spectrum")]
    ZeroWindowSum,
}

/// Checks that `x` is non-empty and every sample is finite.
pub(crate) fn check_signal(x: &[f64]) -> Result<(), SignalError> {
    if x.is_empty() {
        return Err(SignalError::EmptySignal);
    }
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(SignalError::NonFinite {
            index,
            value: x[index],
        }),
        None => Ok(()),
    }
}

/// Checks that the sample rate `fs` (Hz) is positive and finite.
pub(crate) fn check_sample_rate(fs: f64) -> Result<(), SignalError> {
    if fs.is_finite() && fs > 0.0 {
        Ok(())
    } else {
        Err(SignalError::InvalidSampleRate { value: fs })
    }
}
