"""A study config's checks, by what they look at, each naming the key; and the schema's messages."""
