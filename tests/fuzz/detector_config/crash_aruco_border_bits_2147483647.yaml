marker_border_bits: 2147483647
