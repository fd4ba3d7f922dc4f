"""The cinematography language: vocabulary, SCD schema, captions."""
