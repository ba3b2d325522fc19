# Placeholder: the mechanism module arrives with issue #5.
