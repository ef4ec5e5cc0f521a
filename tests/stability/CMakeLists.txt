# Filled by the stability suite.
