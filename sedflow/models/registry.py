"""Models are small classes chosen by name from the case config."""


def registrar(table: dict):
    """A decorator factory: @register("name") files the class under that name in table."""
    def register(name: str):
        def deco(cls):
            cls.name = name
            table[name] = cls
            return cls
        return deco
    return register
