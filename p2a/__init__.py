"""p2a: Prompt2Auto."""
