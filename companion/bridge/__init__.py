"""Bytes in and out: serial/UDP links, MAVLink framing without decoding, the router by sysid/compid,
MAVLink 2 signing of the GCS link."""
