"""The GCS's UDP link, MAVLink decoding with counted errors, and MAVLink 2 signing."""
