"""The `asset-convert ycb|mso|mesh` sub-commands."""
