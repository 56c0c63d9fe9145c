name: gt
options: {}
