# only comments
# expect: comment_only\.yaml' is empty

