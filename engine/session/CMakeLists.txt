# Session I/O library (filled by the sessions work).
